#include "chute_client/recorder.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "chute_client/errors.hpp"
#include "chute_client/recording_metadata.hpp"
#include "chute_client/requests.hpp"
#include "chute_client/series.hpp"
#include "chute_files/errors.hpp"
#include "chute_files/hdf5_data.hpp"

namespace chute::client {

namespace h5 = chute_files::h5;
using google::protobuf::RepeatedField;

namespace {

using BinField = std::function<const RepeatedField<double>&(const v1::ProfileFrame&)>;

std::vector<std::pair<std::string, BinField>> bin_fields() {
  std::vector<std::pair<std::string, BinField>> fields;
#define CHUTE_BIN(name)      \
  fields.emplace_back(#name, \
                      [](const v1::ProfileFrame& f) -> const RepeatedField<double>& { return f.name(); })
  CHUTE_BIN(z);
  CHUTE_BIN(particle_count);
  CHUTE_BIN(volume_fraction);
  CHUTE_BIN(velocity_x);
  CHUTE_BIN(velocity_y);
  CHUTE_BIN(velocity_z);
  CHUTE_BIN(spin_x);
  CHUTE_BIN(spin_y);
  CHUTE_BIN(spin_z);
  CHUTE_BIN(temperature_x);
  CHUTE_BIN(temperature_y);
  CHUTE_BIN(temperature_z);
  CHUTE_BIN(temperature);
  CHUTE_BIN(strain_rate);
#undef CHUTE_BIN
#define CHUTE_STRESS(part, c) \
  fields.emplace_back(        \
      #part "_" #c, [](const v1::ProfileFrame& f) -> const RepeatedField<double>& { return f.part().c(); })
#define CHUTE_STRESS6(part) \
  CHUTE_STRESS(part, xx);   \
  CHUTE_STRESS(part, yy);   \
  CHUTE_STRESS(part, zz);   \
  CHUTE_STRESS(part, xy);   \
  CHUTE_STRESS(part, xz);   \
  CHUTE_STRESS(part, yz)
  CHUTE_STRESS6(stress_kinetic);
  CHUTE_STRESS6(stress_contact);
#undef CHUTE_STRESS6
#undef CHUTE_STRESS
  return fields;
}

using DoubleField = std::function<double(const v1::TraceSample&)>;
using CountField = std::function<std::uint64_t(const v1::TraceSample&)>;

// A new series, or with `append` the file's existing one.
Series make_series(bool append, hid_t location, const std::string& name, hid_t type, int columns) {
  return append ? Series::open(location, name, type) : Series(location, name, type, columns);
}

// A column of doubles added to the format after a recording was begun: in a
// continued recording that lacks it, it is made and holds NaN for the rows
// already there, so that the recording goes on instead of failing.
Series added_column(bool append, hid_t location, const std::string& name, std::size_t existing_rows) {
  if (!append || H5Lexists(location, name.c_str(), H5P_DEFAULT) > 0)
    return make_series(append, location, name, H5T_IEEE_F64LE, -1);
  Series column(location, name, H5T_IEEE_F64LE, -1);
  const double missing = std::nan("");
  for (std::size_t r = 0; r < existing_rows; ++r) column.append(&missing);
  return column;
}

// A group's header series: sequence, step, time, and the server instance
// that numbered the sequence (so that a recording can be continued).
struct HeaderSeries {
  Series sequence, step, time, server_instance;
  HeaderSeries() = default;
  HeaderSeries(hid_t group, bool append)
      : sequence(make_series(append, group, "sequence", H5T_STD_U64LE, -1)),
        step(make_series(append, group, "step", H5T_STD_I64LE, -1)),
        time(make_series(append, group, "time", H5T_IEEE_F64LE, -1)),
        server_instance(make_series(append, group, "server_instance", H5T_STD_U64LE, -1)) {}
  void append(const v1::StreamHeader& header) {
    const std::uint64_t s = header.sequence();
    const std::int64_t st = header.step();
    const double t = header.time();
    const std::uint64_t instance = header.server_instance();
    sequence.append(&s);
    step.append(&st);
    time.append(&t);
    server_instance.append(&instance);
  }
  // The last message's header, if any.
  std::optional<Recorder::LastMessage> last() const {
    if (sequence.rows() == 0 || server_instance.rows() != sequence.rows()) return std::nullopt;
    Recorder::LastMessage m;
    sequence.read_last(H5T_NATIVE_UINT64, &m.sequence);
    server_instance.read_last(H5T_NATIVE_UINT64, &m.server_instance);
    step.read_last(H5T_NATIVE_INT64, &m.step);
    return m;
  }
};

h5::Datatype text_type() {
  h5::Datatype type(H5Tcopy(H5T_C_S1), "cannot make a string type");
  h5::check(H5Tset_size(type, H5T_VARIABLE), "cannot make a variable-length string type");
  h5::check(H5Tset_cset(type, H5T_CSET_UTF8), "cannot set a string type's character set");
  return type;
}

template <class Enum>
void write_enum_legend(hid_t object, const google::protobuf::EnumDescriptor* descriptor) {
  std::string legend;
  for (int i = 0; i < descriptor->value_count(); ++i)
    legend +=
        (i ? ", " : "") + std::to_string(descriptor->value(i)->number()) + " " + descriptor->value(i)->name();
  h5::write_string_attribute(object, "values", legend);
}

}  // namespace

struct Recorder::Impl {
  h5::File file;
  h5::Group profiles, traces, commands, status, gaps;
  // profiles
  HeaderSeries profile_header;
  Series start_step, end_step, start_time, end_time, samples, min_tilt, max_tilt;
  std::vector<std::pair<std::string, BinField>> bins = bin_fields();
  std::vector<Series> bin_series;
  // traces
  HeaderSeries trace_header;
  std::vector<std::pair<DoubleField, Series>> trace_doubles;
  std::vector<std::pair<CountField, Series>> trace_counts;
  // commands
  HeaderSeries command_header;
  Series command_step, command_wall, command_request, command_request_id;
  // status
  HeaderSeries status_header;
  Series status_event, status_flow, status_reason;
  std::map<std::string, Series> gap_series;
  h5::Datatype text = text_type();

  Impl(const std::string& path, bool append) {
    file = append ? h5::open_file(path, true) : h5::create_file(path);
    const auto group = [&](const char* name) {
      return append ? h5::open_group(file, name) : h5::create_group(file, name);
    };
    const auto series = [&](hid_t location, const std::string& name, hid_t type, int columns) {
      return make_series(append, location, name, type, columns);
    };
    profiles = group("profiles");
    traces = group("traces");
    commands = group("commands");
    status = group("status");
    gaps = group("gaps");
    // A recorder killed inside a flush may have left the newest row in some
    // datasets of a group only; appending after it would shift every later
    // row, so each group goes back to the rows all its datasets have before
    // its series are opened. (The gaps are one series per kind, not a group
    // of columns.)
    if (append)
      for (const hid_t g : {hid_t{profiles}, hid_t{traces}, hid_t{commands}, hid_t{status}})
        drop_incomplete_rows(g);

    profile_header = HeaderSeries(profiles, append);
    start_step = series(profiles, "start_step", H5T_STD_I64LE, -1);
    end_step = series(profiles, "end_step", H5T_STD_I64LE, -1);
    start_time = series(profiles, "start_time", H5T_IEEE_F64LE, -1);
    end_time = series(profiles, "end_time", H5T_IEEE_F64LE, -1);
    samples = series(profiles, "samples", H5T_STD_I32LE, -1);
    min_tilt = added_column(append, profiles, "min_tilt_deg", start_step.rows());
    max_tilt = added_column(append, profiles, "max_tilt_deg", start_step.rows());
    for (const auto& [name, field] : bins) bin_series.push_back(series(profiles, name, H5T_IEEE_F64LE, 0));

    trace_header = HeaderSeries(traces, append);
#define CHUTE_TD(name)                                                          \
  trace_doubles.emplace_back([](const v1::TraceSample& t) { return t.name(); }, \
                             series(traces, #name, H5T_IEEE_F64LE, -1))
    CHUTE_TD(kinetic_energy_per_particle);
    CHUTE_TD(translational_energy_per_particle);
    CHUTE_TD(rotational_energy_per_particle);
    CHUTE_TD(potential_energy_per_particle);
    CHUTE_TD(elastic_energy_per_particle);
    CHUTE_TD(mean_velocity_x);
    CHUTE_TD(base_surface);
    CHUTE_TD(height);
    CHUTE_TD(max_overlap_ratio);
#undef CHUTE_TD
    // NaN where a server before this field sent none: never a tilt of 0.
    trace_doubles.emplace_back(
        [](const v1::TraceSample& t) { return t.has_tilt_deg() ? t.tilt_deg() : std::nan(""); },
        added_column(append, traces, "tilt_deg", trace_header.sequence.rows()));
    trace_counts.emplace_back([](const v1::TraceSample& t) { return t.mobile_count(); },
                              series(traces, "mobile_count", H5T_STD_U64LE, -1));
    trace_counts.emplace_back([](const v1::TraceSample& t) { return t.contact_count(); },
                              series(traces, "contact_count", H5T_STD_U64LE, -1));

    command_header = HeaderSeries(commands, append);
    command_step = series(commands, "applied_step", H5T_STD_I64LE, -1);
    command_wall = series(commands, "wall_time_unix_ns", H5T_STD_I64LE, -1);
    command_request = series(commands, "request", text, -1);
    command_request_id = series(commands, "request_id", H5T_STD_U64LE, -1);

    status_header = HeaderSeries(status, append);
    status_event = series(status, "event", H5T_STD_I32LE, -1);
    if (!append)
      write_enum_legend<v1::RunStatus::Event>(status_event.id(), v1::RunStatus::Event_descriptor());
    status_flow = series(status, "flow_state", H5T_STD_I32LE, -1);
    if (!append) write_enum_legend<v1::FlowState>(status_flow.id(), v1::FlowState_descriptor());
    status_reason = series(status, "reason", text, -1);

    for (const char* kind : kKinds) gap_series.emplace(kind, series(gaps, kind, H5T_STD_U64LE, 2));
    flush();
  }

  void flush() { h5::check(H5Fflush(file, H5F_SCOPE_GLOBAL), "cannot flush the recording"); }

  void write(const Received& received) {
    const v1::StreamMessage& m = received.message;
    if (received.gap) {
      auto it = gap_series.find(received.kind);
      if (it != gap_series.end()) {
        const std::uint64_t row[2] = {received.gap->first, received.gap->last};
        it->second.append(row, 2);
      }
    }
    switch (m.body_case()) {
      case v1::StreamMessage::kProfile: {
        const v1::ProfileFrame& f = m.profile();
        profile_header.append(m.header());
        const std::int64_t s0 = f.start_step(), s1 = f.end_step();
        const double t0 = f.start_time(), t1 = f.end_time();
        const std::int32_t n = f.samples();
        start_step.append(&s0);
        end_step.append(&s1);
        start_time.append(&t0);
        end_time.append(&t1);
        samples.append(&n);
        const double low = f.has_min_tilt_deg() ? f.min_tilt_deg() : std::nan("");
        const double high = f.has_max_tilt_deg() ? f.max_tilt_deg() : std::nan("");
        min_tilt.append(&low);
        max_tilt.append(&high);
        for (std::size_t i = 0; i < bins.size(); ++i) {
          const RepeatedField<double>& values = bins[i].second(f);
          bin_series[i].append(values.data(), static_cast<std::size_t>(values.size()));
        }
        break;
      }
      case v1::StreamMessage::kTrace: {
        trace_header.append(m.header());
        for (auto& [field, series] : trace_doubles) {
          const double v = field(m.trace());
          series.append(&v);
        }
        for (auto& [field, series] : trace_counts) {
          const std::uint64_t v = field(m.trace());
          series.append(&v);
        }
        break;
      }
      case v1::StreamMessage::kAppliedCommand: {
        command_header.append(m.header());
        const std::int64_t step = m.applied_command().step();
        const std::int64_t wall = m.applied_command().wall_time_unix_ns();
        // The request id is the client's choice: kept apart, so that the same
        // protocol gives the same /commands/request twice.
        v1::Request request = m.applied_command().command();
        const std::uint64_t request_id = request.request_id();
        request.clear_request_id();
        const std::string json = to_json_line(request);
        const char* text_ptr = json.c_str();
        command_step.append(&step);
        command_wall.append(&wall);
        command_request.append(&text_ptr);
        command_request_id.append(&request_id);
        break;
      }
      case v1::StreamMessage::kStatus: {
        status_header.append(m.header());
        const std::int32_t event = m.status().event();
        const std::int32_t flow = m.status().flow_state();
        const char* reason = m.status().reason().c_str();
        status_event.append(&event);
        status_flow.append(&flow);
        status_reason.append(&reason);
        break;
      }
      default:
        break;
    }
    flush();
  }
};

Recorder::Recorder(const std::string& path, bool append) : path_(path) {
  if (!append) part_path_ = path + ".part";
  try {
    impl_ = std::make_unique<Impl>(append ? path : part_path_, append);
  } catch (const chute_files::Error& e) {
    throw ClientError(kUsage, "cannot record to " + path + ": " + e.what());
  }
}

void Recorder::take_name() {
  if (part_path_.empty()) return;
  std::error_code error;
  std::filesystem::rename(part_path_, path_, error);
  if (error) throw ClientError(kUsage, "cannot record to " + path_ + ": " + error.message());
  part_path_.clear();
}

Recorder::~Recorder() = default;

void Recorder::set_run(const std::string& run_id, const std::string& scene_json) {
  h5::write_string_attribute(impl_->file, "run_id", run_id);
  h5::write_string_dataset(impl_->file, "scene", scene_json);
  describe_recording(impl_->file, CHUTE_VERSION);
  impl_->flush();
  take_name();
}

void Recorder::write(const Received& received) { impl_->write(received); }

std::map<std::string, Recorder::LastMessage> Recorder::last_messages() const {
  std::map<std::string, LastMessage> last;
  const std::pair<const char*, const HeaderSeries*> groups[] = {{"profile", &impl_->profile_header},
                                                                {"trace", &impl_->trace_header},
                                                                {"status", &impl_->status_header},
                                                                {"command", &impl_->command_header}};
  for (const auto& [kind, header] : groups)
    if (auto l = header->last()) last[kind] = *l;
  return last;
}

void Recorder::close() {
  if (!impl_) return;
  impl_->flush();
  take_name();
  impl_.reset();  // datasets and groups first, the file last (declared first)
}

}  // namespace chute::client
