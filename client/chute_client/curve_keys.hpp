#pragma once
// A client's side of the service's CURVE authentication (server/README.md,
// Authentication): the server's public key and the client's key pair, from
// key files (chute_files/key_file.hpp), set on a socket before it connects.
#include <string>
#include <zmq.hpp>

namespace chute::client {

struct CurveClientKeys {
  std::string server_public, client_public, client_secret;  // Z85; all "" without CURVE
  bool enabled() const { return !server_public.empty(); }
};

// From the server's public key file (its .pub, or any file with a
// "public = KEY" line) and the client's key pair file. Throws
// ClientError(kUsage) naming the file.
CurveClientKeys read_curve_keys(const std::string& server_key_file, const std::string& client_key_file);

// Makes `socket` a CURVE client of the server (no-op when !keys.enabled()).
void apply_curve(zmq::socket_t& socket, const CurveClientKeys& keys);

// Writes a new key pair to `path` (secret, mode 0600) and path + ".pub".
void generate_key_files(const std::string& path);

}  // namespace chute::client
