#pragma once
// A Foxglove WebSocket protocol server (subprotocol foxglove.websocket.v1: serverInfo, advertise,
// subscribe / unsubscribe, binary message frames), on websocketpp over standalone Asio, that also
// serves the view's page over HTTP on the same port. Each client has a bounded queue: when a slow
// or stalled client lets it fill, its oldest messages are dropped and counted, so the publisher
// never waits. A client that breaks the protocol (bad JSON, unknown op, binary frames, frames over
// the size limit, subscriptions to unknown channels or ids) is dropped with a log line.
// Compiled as C++17: websocketpp 0.8 does not build as C++20.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <string_view>

#include "mapless/view/channel.hpp"

namespace mapless::view {

/// Settings of a FoxgloveServer.
struct ServerOptions {
  /// Address to listen on; loopback unless the user asks for another.
  std::string bind = "127.0.0.1";
  /// TCP port; 0 picks a free one (see FoxgloveServer::port()).
  int port = 8765;
  /// Messages queued per client before its oldest are dropped.
  std::size_t queue_messages = 512;
  /// Largest frame a client may send, bytes.
  std::size_t max_client_frame_bytes = 64 * 1024;
  /// Name in serverInfo.
  std::string name = "mapless-view";
  /// Where log lines go (default: stderr).
  std::function<void(const std::string&)> log;
  /// Channels whose latest message a new subscriber gets at once (the map: sent once per episode).
  std::vector<std::uint16_t> latched_channels;
  /// Extra figures for GET /status (JSON), called on the server's thread.
  std::function<nlohmann::json()> status;
};

/// Counters of a FoxgloveServer, since it started.
struct ServerStats {
  std::uint64_t clients_connected = 0;
  std::uint64_t clients_open = 0;
  std::uint64_t clients_dropped = 0;  // for breaking the protocol
  std::uint64_t messages_sent = 0;
  std::uint64_t messages_dropped = 0;  // oldest dropped from a full client queue
};

/// The server. Thread-safe: publish() may be called from any thread and never blocks on a client.
class FoxgloveServer {
 public:
  /// Starts listening; throws BuildError naming the address if it cannot (port in use, bad address).
  FoxgloveServer(std::vector<ChannelInfo> channels, ServerOptions options);
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// The port it listens on.
  int port() const;
  /// Queues messages for every client subscribed to their channels.
  void publish(std::vector<EncodedMessage> messages);
  ServerStats stats() const;
  /// Closes every connection and stops; idempotent.
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The page's files, compiled in ("index.html"); empty for an unknown name.
std::string_view page_asset(const std::string& name);

}  // namespace mapless::view
