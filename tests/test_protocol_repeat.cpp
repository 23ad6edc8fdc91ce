// The promise of scheduled protocols: examples/protocols/quick.protocol run
// twice, on two fresh servers with 1 and 2 engine threads, records the same
// file, dataset for dataset and byte for byte, apart from the wall-clock
// times of the commands, the request ids the client picked and the server
// process that numbered each message.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "test_child.hpp"
#include "test_server_util.hpp"

using namespace server_test;

namespace {

// Every dataset of a file: its path and its values as bytes (strings as
// their text, joined with NULs), read with the native form of its type.
std::map<std::string, std::string> datasets(const std::string& path) {
  std::map<std::string, std::string> out;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return out;
  const auto visit = [](hid_t root, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type != H5O_TYPE_DATASET) return 0;
    auto& result = *static_cast<std::map<std::string, std::string>*>(data);
    const hid_t d = H5Dopen2(root, name, H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    const hid_t stored = H5Dget_type(d);
    std::string bytes;
    if (H5Tget_class(stored) == H5T_STRING && H5Tis_variable_str(stored) > 0) {
      std::vector<char*> raw(static_cast<std::size_t>(n), nullptr);
      const hid_t type = H5Tcopy(H5T_C_S1);
      H5Tset_size(type, H5T_VARIABLE);
      H5Tset_cset(type, H5Tget_cset(stored));
      if (n > 0) H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
      for (char* s : raw) {
        bytes += s ? s : "";
        bytes.push_back('\0');
      }
      if (n > 0) H5Dvlen_reclaim(type, space, H5P_DEFAULT, raw.data());
      H5Tclose(type);
    } else {
      const hid_t type = H5Tget_native_type(stored, H5T_DIR_ASCEND);
      bytes.resize(static_cast<std::size_t>(n) * H5Tget_size(type));
      if (n > 0) H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
      H5Tclose(type);
    }
    result[name] = bytes;
    H5Tclose(stored);
    H5Sclose(space);
    H5Dclose(d);
    return 0;
  };
  H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, visit, &out, H5O_INFO_BASIC);
  H5Fclose(file);
  return out;
}

// Runs the quick protocol on a fresh server; returns the recording's path.
std::string record_quick_protocol(const std::filesystem::path& dir, const std::string& threads) {
  std::filesystem::create_directories(dir);
  const auto [commands, stream] = free_endpoints();
  Chuted server(commands, stream, (dir / "runs").string(), {"--threads", threads});
  std::ifstream in(std::string(CHUTE_SOURCE_DIR) + "/examples/protocols/quick.protocol");
  std::stringstream text;
  text << in.rdbuf();
  const std::string recording = (dir / "quick.h5").string();
  const std::string protocol =
      std::regex_replace(text.str(), std::regex("record quick\\.h5"), "record " + recording);
  EXPECT_NE(protocol, text.str()) << "quick.protocol no longer records quick.h5";
  const std::string protocol_path = (dir / "quick.protocol").string();
  std::ofstream(protocol_path) << protocol;
  Child client(
      {CHUTECTL_PATH, "--commands", commands, "--stream", stream, "--quiet", "protocol", protocol_path},
      true);
  const int status = client.finish();
  EXPECT_TRUE(exited_zero(status)) << "chutectl protocol exited with " << status;
  return recording;
}

TEST(ProtocolRepeat, TheQuickProtocolRecordsTheSameTwiceOnOneAndTwoThreads) {
  const auto dir = temp_dir("chute-protocol-repeat");
  const auto first = datasets(record_quick_protocol(dir / "one", "1"));
  const auto second = datasets(record_quick_protocol(dir / "two", "2"));
  ASSERT_FALSE(first.empty());
  ASSERT_GT(first.count("traces/kinetic_energy_per_particle"), 0u);
  EXPECT_GT(first.at("traces/kinetic_energy_per_particle").size(), 900u * sizeof(double));
  ASSERT_EQ(first.size(), second.size());
  const std::set<std::string> wall_clock = {"commands/wall_time_unix_ns", "commands/request_id"};
  int compared = 0;
  for (const auto& [name, bytes] : first) {
    ASSERT_EQ(second.count(name), 1u) << name;
    const bool server_process =
        name.size() > 16 && name.compare(name.size() - 16, 16, "/server_instance") == 0;
    if (wall_clock.count(name) || server_process) continue;
    EXPECT_TRUE(bytes == second.at(name)) << name << " differs";
    ++compared;
  }
  RecordProperty("datasets_compared", compared);
  std::filesystem::remove_all(dir);
}

}  // namespace
