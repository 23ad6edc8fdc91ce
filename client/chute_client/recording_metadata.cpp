#include "chute_client/recording_metadata.hpp"

#include <chrono>
#include <ctime>
#include <map>
#include <vector>

#include "chute_files/hdf5_data.hpp"

namespace chute::client {

namespace {

namespace h5 = chute_files::h5;

const std::map<std::string, DatasetMeaning>& table() {
  static const std::map<std::string, DatasetMeaning> t = [] {
    std::map<std::string, DatasetMeaning> m;
    const std::string v = "sqrt(g d)", w = "sqrt(g/d)", e = "m g d", stress = "m g / d^2";
    m["profiles/z"] = {"d", "bin centre, height above the base's surface"};
    m["profiles/particle_count"] = {
        "1", "mobile particles in the bin (shared by the volume of each sphere inside it)"};
    m["profiles/volume_fraction"] = {"1", "phi: the volume fraction of mobile spheres"};
    for (const char* c : {"x", "y", "z"}) {
      m[std::string("profiles/velocity_") + c] = {
          v, std::string("mass-weighted mean velocity, ") + c + " component"};
      m[std::string("profiles/spin_") + c] = {w, std::string("mean angular velocity, ") + c + " component"};
      m[std::string("profiles/temperature_") + c] = {
          "g d",
          std::string("granular temperature T_") + c + " = <v_" + c + "^2> - <v_" + c + ">^2 over the frame"};
    }
    m["profiles/temperature"] = {"g d", "T = T_x + T_y + T_z"};
    m["profiles/strain_rate"] = {w, "dv_x/dz, central difference of the frame's v_x"};
    const char* parts[][2] = {{"stress_kinetic", "kinetic (streaming) stress"},
                              {"stress_contact", "contact stress (branch vectors shared among bins)"}};
    for (const auto& [part, what] : parts)
      for (const char* c : {"xx", "yy", "zz", "xy", "xz", "yz"})
        m[std::string("profiles/") + part + "_" + c] = {
            stress,
            std::string(what) + ", component " + c + ", compression positive (sigma_zz: weight above)"};
    m["profiles/start_step"] = {"step", "first step of the frame's window"};
    m["profiles/end_step"] = {"step", "last step of the frame's window"};
    m["profiles/start_time"] = {"tau", "simulated time at start_step"};
    m["profiles/end_time"] = {"tau", "simulated time at end_step"};
    m["profiles/samples"] = {"1", "samples averaged in the frame"};
    m["profiles/min_tilt_deg"] = {"deg", "lowest tilt the steps of the frame's window integrated with"};
    m["profiles/max_tilt_deg"] = {"deg", "highest tilt the steps of the frame's window integrated with"};
    m["traces/kinetic_energy_per_particle"] = {
        e, "kinetic energy per mobile particle, translational + rotational"};
    m["traces/translational_energy_per_particle"] = {e, "translational kinetic energy per mobile particle"};
    m["traces/rotational_energy_per_particle"] = {e, "rotational kinetic energy per mobile particle"};
    m["traces/potential_energy_per_particle"] = {e, "gravitational energy per mobile particle (x unwrapped)"};
    m["traces/elastic_energy_per_particle"] = {e, "elastic energy of the contacts per mobile particle"};
    m["traces/mean_velocity_x"] = {v, "mean v_x of the mobile particles"};
    m["traces/base_surface"] = {"d", "z of the base's surface"};
    m["traces/height"] = {"d", "pile height above the base's surface"};
    m["traces/max_overlap_ratio"] = {"1", "largest overlap over the smaller diameter"};
    m["traces/tilt_deg"] = {"deg", "the tilt the sample's step integrated with, as the run applied it"};
    m["traces/mobile_count"] = {"1", "mobile particles"};
    m["traces/contact_count"] = {"1", "contacts (touching pairs)"};
    m["commands/applied_step"] = {"step", "the command applied after this step, before the next"};
    m["commands/wall_time_unix_ns"] = {"ns", "when the server accepted it (Unix time)"};
    m["commands/request"] = {"JSON", "the chute.v1.Request as accepted, without its request_id"};
    m["commands/request_id"] = {"1", "the request id its client chose"};
    m["status/event"] = {"enum", "chute.v1.RunStatus.Event (attribute values lists them)"};
    m["status/flow_state"] = {"enum", "chute.v1.FlowState after the event (attribute values lists them)"};
    m["status/reason"] = {"text", "why the run failed, for FAILED"};
    for (const char* group : {"profiles", "traces", "commands", "status"}) {
      const std::string g = group;
      m[g + "/sequence"] = {"1",
                            "the stream's sequence number of the message (per run, kind and server process)"};
      m[g + "/step"] = {"step", "the run's step when the message was sent"};
      m[g + "/time"] = {"tau", "the run's simulated time when the message was sent"};
      m[g + "/server_instance"] = {"1", "the server process that numbered the message"};
    }
    for (const char* kind : {"profile", "trace", "status", "command"})
      m[std::string("gaps/") + kind] = {
          "1", std::string("first and last sequence numbers of ") + kind + " messages that never arrived"};
    m["scene"] = {"JSON", "the run's complete chute.v1.Scene"};
    return m;
  }();
  return t;
}

herr_t describe_one(hid_t root, const char* name, const H5O_info_t* info, void*) {
  if (info->type != H5O_TYPE_DATASET) return 0;
  const DatasetMeaning m = meaning_of(name);
  if (m.units.empty()) return 0;
  const h5::Dataset d(H5Dopen2(root, name, H5P_DEFAULT), std::string("cannot open ") + name);
  if (H5Aexists(d, "units") <= 0) h5::write_string_attribute(d, "units", m.units);
  if (H5Aexists(d, "description") <= 0) h5::write_string_attribute(d, "description", m.description);
  return 0;
}

}  // namespace

DatasetMeaning meaning_of(const std::string& path) {
  const auto it = table().find(path);
  return it == table().end() ? DatasetMeaning{} : it->second;
}

void describe_recording(hid_t file, const std::string& project_version) {
  h5::check(H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, describe_one, nullptr, H5O_INFO_BASIC),
            "cannot describe the recording's datasets");
  if (H5Aexists(file, "format") > 0) return;  // continued: described when made
  h5::write_string_attribute(file, "format", kRecordingFormat);
  h5::write_attribute<std::int64_t>(file, "format_version", kRecordingVersion);
  h5::write_string_attribute(file, "project_version", project_version);
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  h5::write_string_attribute(file, "created", text);
  h5::write_string_attribute(file, "units",
                             "d = m = g = 1: lengths in d, masses in m, time in tau = sqrt(d/g)");
}

}  // namespace chute::client
