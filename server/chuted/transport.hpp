#pragma once
// The server's transport, on the I/O thread: the ROUTER (commands), the
// XPUB (stream) and the inproc PULL that the run threads and the RunMaker
// push into; CURVE on both sockets; the framing of a request (identity,
// empty delimiter, one chute.v1.Request) and of a reply; the latest stream
// message of each topic. What a request means is the RequestHandler's
// (dispatcher.hpp); this knows only how it arrives and leaves.
#include <chrono>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "chuted/curve_auth.hpp"
#include "chuted/links.hpp"
#include "chuted/options.hpp"
#include "chuted/stream_cache.hpp"

namespace chute::server {

class Transport : public Clients, public RunLinks {
 public:
  // Binds both sockets ("tcp://127.0.0.1:*" picks a free port), with CURVE
  // when `options` give a key pair, or checks that nothing is bound beyond
  // loopback without it. Throws std::runtime_error naming the option.
  explicit Transport(const ServerOptions& options);
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  const std::string& commands_endpoint() const { return commands_endpoint_; }
  const std::string& stream_endpoint() const { return stream_endpoint_; }
  // The client keys that may shut the server down (--admin-keys); empty: all.
  const std::set<std::string>& admins() const { return admins_; }

  // Waits up to `timeout` for input, then hands on what arrived: what the
  // runs pushed first, then one request, then subscriptions.
  void poll(std::chrono::milliseconds timeout, RequestHandler& handler);
  // Forwards what the runs push until nothing came for `timeout`.
  void drain_internal(std::chrono::milliseconds timeout, RequestHandler& handler);

  void reply(const std::string& identity, const v1::Reply& reply) override;
  std::vector<std::string> latest_messages(const std::string& prefix) override;
  std::unique_ptr<RunOutput> output_for(const std::string& run_id) override;
  std::function<void()> made_signal() override;

 private:
  void secure_sockets(const ServerOptions& options);
  void on_command(RequestHandler& handler);
  void on_subscription();
  void on_internal(RequestHandler& handler);

  long long max_request_bytes_;
  zmq::context_t context_;
  std::unique_ptr<ZapAuthenticator> authenticator_;  // with CURVE: admits the allowed keys
  std::set<std::string> admins_;
  zmq::socket_t router_, xpub_, pull_;
  std::string commands_endpoint_, stream_endpoint_, inproc_;
  StreamCache cache_;
  std::uint64_t instance_ = new_server_instance();  // StreamHeader.server_instance
};

}  // namespace chute::server
