#pragma once
// ZeroMQ CURVE keys in text files, for the service's authentication
// (server/README.md, Authentication). A key is 40 characters of Z85 (32
// bytes). A key pair file holds
//     public = <key>
//     secret = <key>
// (and lines starting with #, comments), is written readable by its owner only, and has a companion
// <file>.pub with the public line alone, the one to hand to the other side.
// An allow-list is a file of public keys: one per line, bare or as
// "public = <key>" (so .pub files can be concatenated into one).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace chute_files {

struct CurveKeyPair {
  std::string public_key, secret_key;  // Z85; secret_key is "" when read from a .pub file
};

// Throws Error naming the file and the line for anything but keys.
CurveKeyPair read_key_file(const std::string& path);
std::vector<std::string> read_public_keys(const std::string& path);
// Writes `path` (mode 0600, both keys) and path + ".pub" (the public key).
void write_key_files(const std::string& path, const CurveKeyPair& keys);

// 40 characters of the Z85 alphabet.
bool is_z85_key(const std::string& text);
// The 32 bytes a key (is_z85_key) stands for, as ZeroMQ's CURVE options take them.
std::array<std::uint8_t, 32> key_bytes(const std::string& z85_key);

}  // namespace chute_files
