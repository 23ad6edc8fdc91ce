#include "chute_client/curve_keys.hpp"

#include <array>
#include <cstdint>

#include "chute_client/errors.hpp"
#include "chute_files/errors.hpp"
#include "chute_files/key_file.hpp"

namespace chute::client {

CurveClientKeys read_curve_keys(const std::string& server_key_file, const std::string& client_key_file) {
  if (server_key_file.empty() != client_key_file.empty())
    throw ClientError(kUsage, "--server-key and --client-key go together (CURVE needs both)");
  CurveClientKeys keys;
  if (server_key_file.empty()) return keys;
  if (!zmq_has("curve")) throw ClientError(kUsage, "--server-key: this libzmq was built without CURVE");
  try {
    keys.server_public = chute_files::read_key_file(server_key_file).public_key;
    const chute_files::CurveKeyPair mine = chute_files::read_key_file(client_key_file);
    if (mine.secret_key.empty())
      throw ClientError(kUsage, client_key_file + ": holds no secret key (--client-key takes the key pair)");
    keys.client_public = mine.public_key;
    keys.client_secret = mine.secret_key;
  } catch (const chute_files::Error& e) {
    throw ClientError(kUsage, e.what());
  }
  return keys;
}

void apply_curve(zmq::socket_t& socket, const CurveClientKeys& keys) {
  if (!keys.enabled()) return;
  const auto server = chute_files::key_bytes(keys.server_public),
             mine = chute_files::key_bytes(keys.client_public),
             secret = chute_files::key_bytes(keys.client_secret);
  socket.set(zmq::sockopt::curve_serverkey, zmq::const_buffer(server.data(), server.size()));
  socket.set(zmq::sockopt::curve_publickey, zmq::const_buffer(mine.data(), mine.size()));
  socket.set(zmq::sockopt::curve_secretkey, zmq::const_buffer(secret.data(), secret.size()));
}

void generate_key_files(const std::string& path) {
  std::array<char, 41> pub{}, secret{};
  if (zmq_curve_keypair(pub.data(), secret.data()) != 0)
    throw ClientError(kUsage, "cannot make a CURVE key pair: this libzmq was built without CURVE");
  try {
    chute_files::write_key_files(path, {std::string(pub.data(), 40), std::string(secret.data(), 40)});
  } catch (const chute_files::Error& e) {
    throw ClientError(kUsage, e.what());
  }
}

}  // namespace chute::client
