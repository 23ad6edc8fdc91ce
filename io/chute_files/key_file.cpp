#include "chute_files/key_file.hpp"

#include <sys/stat.h>
#include <zmq.h>

#include <cstring>
#include <fstream>
#include <string_view>

#include "chute_files/errors.hpp"
#include "chute_files/files.hpp"

namespace chute_files {

namespace {

constexpr std::string_view kZ85 =
    "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";

std::string trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return "";
  const auto last = s.find_last_not_of(" \t\r");
  return std::string(s.substr(first, last - first + 1));
}

// Each meaningful line of the file as (name, value): "public = K" gives
// ("public", K), a bare key ("", K).
template <class F>
void for_each_line(const std::string& path, F&& f) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the key file: " + std::strerror(errno));
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    // A comment is a whole line: '#' is in Z85's alphabet, so it may be in a key.
    const std::string text = trimmed(line);
    if (text.empty() || text[0] == '#') continue;
    const auto eq = text.find('=');
    // Z85 has '=' in its alphabet: a line is "name = key" only when the name is a word.
    const std::string name = eq == std::string::npos ? "" : trimmed(std::string_view(text).substr(0, eq));
    const bool named = name == "public" || name == "secret";
    const std::string value = named ? trimmed(std::string_view(text).substr(eq + 1)) : text;
    if (!is_z85_key(value))
      throw Error(path + ":" + std::to_string(number) +
                  ": not a CURVE key (40 characters of Z85, bare or as \"public = KEY\")");
    f(named ? name : std::string(), value);
  }
}

}  // namespace

bool is_z85_key(const std::string& text) {
  return text.size() == 40 && text.find_first_not_of(kZ85) == std::string::npos;
}

CurveKeyPair read_key_file(const std::string& path) {
  CurveKeyPair keys;
  for_each_line(path, [&](const std::string& name, const std::string& value) {
    if (name == "secret")
      keys.secret_key = value;
    else if (name == "public")
      keys.public_key = value;
    else
      throw Error(path + ": a key pair file names its keys (\"public = KEY\", \"secret = KEY\")");
  });
  if (keys.public_key.empty()) throw Error(path + ": no \"public = KEY\" line");
  return keys;
}

std::vector<std::string> read_public_keys(const std::string& path) {
  std::vector<std::string> keys;
  for_each_line(path, [&](const std::string& name, const std::string& value) {
    if (name == "secret") throw Error(path + ": holds a secret key; an allow-list holds public keys only");
    keys.push_back(value);
  });
  return keys;
}

void write_key_files(const std::string& path, const CurveKeyPair& keys) {
  if (!is_z85_key(keys.public_key) || !is_z85_key(keys.secret_key))
    throw Error(path + ": not a CURVE key pair");
  const std::string pub = "public = " + keys.public_key + "\n";
  {
    // Readable by its owner only, before the secret goes in.
    const std::string temporary = temporary_name(path);
    std::ofstream out(temporary, std::ios::trunc);
    if (!out || ::chmod(temporary.c_str(), 0600) != 0)
      throw Error(temporary + ": cannot write the key file: " + std::strerror(errno));
    out << "# chute CURVE key pair: keep it secret; hand out " << path << ".pub\n"
        << pub << "secret = " << keys.secret_key << "\n";
    out.close();
    if (!out) throw Error(temporary + ": cannot write the key file");
    commit_file(temporary, path);
  }
  write_text_file_atomically(path + ".pub", "# chute CURVE public key\n" + pub);
}

std::array<std::uint8_t, 32> key_bytes(const std::string& z85_key) {
  std::array<std::uint8_t, 32> key{};
  if (!is_z85_key(z85_key) || !zmq_z85_decode(key.data(), z85_key.c_str()))
    throw Error("not a CURVE key (40 characters of Z85): " + z85_key.substr(0, 40));
  return key;
}

}  // namespace chute_files
