#include "mapless/view/ws_server.hpp"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "mapless/common/status.hpp"

namespace mapless::view {
namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";
// Bytes a client may have in websocketpp's send buffer before its messages wait in our queue.
constexpr std::size_t kMaxBufferedBytes = 1 << 20;

std::string base64(const std::vector<std::uint8_t>& in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (size_t i = 0; i < in.size(); i += 3) {
    const std::uint32_t a = in[i], b = i + 1 < in.size() ? in[i + 1] : 0, c = i + 2 < in.size() ? in[i + 2] : 0;
    const std::uint32_t v = (a << 16) | (b << 8) | c;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

}  // namespace

struct FoxgloveServer::Impl {
  struct Client {
    std::uint64_t id = 0;
    std::string peer;
    std::map<std::uint32_t, std::uint16_t> subscriptions;  // subscription id -> channel
    std::deque<std::string> queue;                          // framed messages waiting
    std::uint64_t dropped = 0;
  };

  std::vector<ChannelInfo> channels;
  ServerOptions options;
  WsServer server;
  std::unique_ptr<asio::steady_timer> pump_timer;
  std::thread thread;
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;  // server thread only
  std::map<std::uint16_t, EncodedMessage> latched;       // server thread only
  std::uint64_t next_client = 1;
  int port = 0;
  std::atomic<bool> stopped{false};
  std::mutex stop_mutex;
  mutable std::mutex stats_mutex;
  ServerStats stats;

  void log(const std::string& line) const {
    if (options.log) {
      options.log(line);
    } else {
      std::cerr << options.name << ": " << line << "\n";
    }
  }

  std::string advertise() const {
    nlohmann::json list = nlohmann::json::array();
    for (size_t i = 0; i < channels.size(); ++i) {
      const auto& c = channels[i];
      const std::string schema = c.schema_encoding == "protobuf" ? base64(c.schema) : std::string(c.schema.begin(), c.schema.end());
      list.push_back({{"id", i}, {"topic", c.topic}, {"encoding", c.message_encoding}, {"schemaName", c.schema_name},
                      {"schema", schema}, {"schemaEncoding", c.schema_encoding}});
    }
    return nlohmann::json{{"op", "advertise"}, {"channels", list}}.dump();
  }

  // Drops a client that broke the protocol: a log line, a close frame with the reason.
  void drop(Hdl hdl, Client& c, websocketpp::close::status::value code, const std::string& why) {
    log("client " + std::to_string(c.id) + " (" + c.peer + ") dropped: " + why);
    {
      std::lock_guard<std::mutex> lock(stats_mutex);
      ++stats.clients_dropped;
    }
    websocketpp::lib::error_code ec;
    server.close(hdl, code, why.substr(0, 120), ec);
    c.queue.clear();
    c.subscriptions.clear();
  }

  void on_message(Hdl hdl, WsServer::message_ptr msg) {
    auto it = clients.find(hdl);
    if (it == clients.end()) return;
    Client& c = it->second;
    if (msg->get_opcode() != websocketpp::frame::opcode::text) {
      drop(hdl, c, websocketpp::close::status::unsupported_data, "binary frame (this server takes no client messages)");
      return;
    }
    const auto j = nlohmann::json::parse(msg->get_payload(), nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      drop(hdl, c, websocketpp::close::status::invalid_payload, "not a JSON object with an \"op\"");
      return;
    }
    const std::string op = j["op"];
    if (op == "subscribe") {
      if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
        drop(hdl, c, websocketpp::close::status::protocol_error, "subscribe without a \"subscriptions\" array");
        return;
      }
      for (const auto& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
            !s["channelId"].is_number_unsigned()) {
          drop(hdl, c, websocketpp::close::status::protocol_error, "a subscription needs unsigned \"id\" and \"channelId\"");
          return;
        }
        const std::uint64_t id = s["id"], channel = s["channelId"];
        if (channel >= channels.size()) {
          drop(hdl, c, websocketpp::close::status::protocol_error,
               "subscribe to channel " + std::to_string(channel) + ", which was never advertised");
          return;
        }
        if (id > 0xFFFFFFFFULL || c.subscriptions.count(static_cast<std::uint32_t>(id)) > 0) {
          drop(hdl, c, websocketpp::close::status::protocol_error, "subscription id " + std::to_string(id) + " already in use or too large");
          return;
        }
        c.subscriptions[static_cast<std::uint32_t>(id)] = static_cast<std::uint16_t>(channel);
        if (const auto last = latched.find(static_cast<std::uint16_t>(channel)); last != latched.end())
          enqueue(c, static_cast<std::uint32_t>(id), last->second);
      }
      pump();
    } else if (op == "unsubscribe") {
      if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
        drop(hdl, c, websocketpp::close::status::protocol_error, "unsubscribe without a \"subscriptionIds\" array");
        return;
      }
      for (const auto& s : j["subscriptionIds"]) {
        if (!s.is_number_unsigned() || c.subscriptions.erase(s.get<std::uint32_t>()) == 0) {
          drop(hdl, c, websocketpp::close::status::protocol_error, "unsubscribe from " + s.dump() + ", which is not subscribed");
          return;
        }
      }
    } else {
      drop(hdl, c, websocketpp::close::status::protocol_error, "unknown op \"" + op.substr(0, 40) + "\"");
    }
  }

  void pump() {
    for (auto& [hdl, c] : clients) {
      websocketpp::lib::error_code ec;
      auto con = server.get_con_from_hdl(hdl, ec);
      if (ec || con->get_state() != websocketpp::session::state::open) continue;
      std::uint64_t sent = 0;
      while (!c.queue.empty() && con->get_buffered_amount() < kMaxBufferedBytes) {
        con->send(c.queue.front().data(), c.queue.front().size(), websocketpp::frame::opcode::binary);
        c.queue.pop_front();
        ++sent;
      }
      if (sent > 0) {
        std::lock_guard<std::mutex> lock(stats_mutex);
        stats.messages_sent += sent;
      }
    }
  }

  void schedule_pump() {
    pump_timer->expires_after(std::chrono::milliseconds(5));
    pump_timer->async_wait([this](const std::error_code& ec) {
      if (ec || stopped.load()) return;
      pump();
      schedule_pump();
    });
  }

  // Queues a Message Data frame (opcode 1, subscription id, receive time, payload) for a client;
  // returns 1 when the queue was full and its oldest message was dropped.
  int enqueue(Client& c, std::uint32_t sub, const EncodedMessage& m) {
    std::string frame(1 + 4 + 8, '\0');
    frame[0] = 0x01;
    for (int i = 0; i < 4; ++i) frame[1 + static_cast<size_t>(i)] = static_cast<char>((sub >> (8 * i)) & 0xFF);
    for (int i = 0; i < 8; ++i) frame[5 + static_cast<size_t>(i)] = static_cast<char>((m.time_ns >> (8 * i)) & 0xFF);
    frame += m.data;
    c.queue.push_back(std::move(frame));
    if (c.queue.size() <= options.queue_messages) return 0;
    c.queue.pop_front();
    ++c.dropped;
    return 1;
  }

  void deliver(const std::vector<EncodedMessage>& messages) {
    std::uint64_t dropped = 0;
    for (const auto& m : messages) {
      for (const auto ch : options.latched_channels)
        if (ch == m.channel) latched[ch] = m;
    }
    for (auto& [hdl, c] : clients) {
      for (const auto& m : messages) {
        for (const auto& [sub, channel] : c.subscriptions) {
          if (channel == m.channel) dropped += static_cast<std::uint64_t>(enqueue(c, sub, m));
        }
      }
    }
    if (dropped > 0) {
      std::lock_guard<std::mutex> lock(stats_mutex);
      stats.messages_dropped += dropped;
    }
    pump();
  }
};

FoxgloveServer::FoxgloveServer(std::vector<ChannelInfo> channels, ServerOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.channels = std::move(channels);
  s.options = std::move(options);
  const std::string where = s.options.bind + ":" + std::to_string(s.options.port);
  s.server.clear_access_channels(websocketpp::log::alevel::all);
  s.server.clear_error_channels(websocketpp::log::elevel::all);
  websocketpp::lib::error_code ec;
  s.server.init_asio(ec);
  if (ec) throw BuildError("view server: " + ec.message());
  s.server.set_reuse_addr(true);
  s.server.set_max_message_size(s.options.max_client_frame_bytes);
  s.server.set_validate_handler([&s](Hdl hdl) {
    auto con = s.server.get_con_from_hdl(hdl);
    for (const auto& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    }
    s.log("refused a WebSocket client from " + con->get_remote_endpoint() + ": it did not ask for subprotocol " + kSubprotocol);
    return false;
  });
  s.server.set_open_handler([&s](Hdl hdl) {
    auto con = s.server.get_con_from_hdl(hdl);
    Impl::Client c;
    c.id = s.next_client++;
    c.peer = con->get_remote_endpoint();
    const nlohmann::json info{{"op", "serverInfo"},
                              {"name", s.options.name},
                              {"capabilities", nlohmann::json::array()},
                              {"supportedEncodings", nlohmann::json::array()},
                              {"metadata", nlohmann::json::object()},
                              {"sessionId", std::to_string(c.id)}};
    con->send(info.dump(), websocketpp::frame::opcode::text);
    con->send(s.advertise(), websocketpp::frame::opcode::text);
    s.clients.emplace(hdl, std::move(c));
    std::lock_guard<std::mutex> lock(s.stats_mutex);
    ++s.stats.clients_connected;
    ++s.stats.clients_open;
  });
  s.server.set_close_handler([&s](Hdl hdl) {
    auto it = s.clients.find(hdl);
    if (it == s.clients.end()) return;
    auto con = s.server.get_con_from_hdl(hdl);
    // websocketpp closes a client whose frame is over the limit itself (1009): say so.
    if (con->get_local_close_code() == websocketpp::close::status::message_too_big) {
      s.log("client " + std::to_string(it->second.id) + " (" + it->second.peer + ") dropped: a frame over " +
            std::to_string(s.options.max_client_frame_bytes) + " bytes");
      std::lock_guard<std::mutex> lock(s.stats_mutex);
      ++s.stats.clients_dropped;
    }
    if (it->second.dropped > 0)
      s.log("client " + std::to_string(it->second.id) + " left; " + std::to_string(it->second.dropped) +
            " messages were dropped from its full queue");
    s.clients.erase(it);
    std::lock_guard<std::mutex> lock(s.stats_mutex);
    --s.stats.clients_open;
  });
  s.server.set_fail_handler([&s](Hdl hdl) {
    if (s.stopped.load()) return;  // connections cut by stop()
    auto con = s.server.get_con_from_hdl(hdl);
    if (con->get_ec()) s.log("a connection from " + con->get_remote_endpoint() + " failed: " + con->get_ec().message());
  });
  s.server.set_message_handler([&s](Hdl hdl, WsServer::message_ptr msg) { s.on_message(hdl, msg); });
  s.server.set_http_handler([&s](Hdl hdl) {
    auto con = s.server.get_con_from_hdl(hdl);
    const std::string resource = con->get_resource();
    if (resource == "/" || resource == "/index.html") {
      const auto page = page_asset("index.html");
      con->set_body(std::string(page));
      con->append_header("Content-Type", "text/html; charset=utf-8");
      con->append_header("Cache-Control", "no-store");
      con->set_status(websocketpp::http::status_code::ok);
    } else if (resource == "/status") {
      nlohmann::json j = s.options.status ? s.options.status() : nlohmann::json::object();
      std::lock_guard<std::mutex> lock(s.stats_mutex);
      j["clients_open"] = s.stats.clients_open;
      j["clients_connected"] = s.stats.clients_connected;
      j["clients_dropped"] = s.stats.clients_dropped;
      j["messages_sent"] = s.stats.messages_sent;
      j["messages_dropped"] = s.stats.messages_dropped;
      con->set_body(j.dump());
      con->append_header("Content-Type", "application/json");
      con->set_status(websocketpp::http::status_code::ok);
    } else {
      con->set_body("not found: " + resource + "\n");
      con->set_status(websocketpp::http::status_code::not_found);
    }
  });
  asio::ip::address address = asio::ip::make_address(s.options.bind, ec);
  if (ec) throw BuildError("view server: --bind " + s.options.bind + ": not an IP address");
  s.server.listen(asio::ip::tcp::endpoint(address, static_cast<unsigned short>(s.options.port)), ec);
  if (ec) throw BuildError("view server: cannot listen on " + where + ": " + ec.message());
  s.server.start_accept(ec);
  if (ec) throw BuildError("view server: cannot accept on " + where + ": " + ec.message());
  s.port = s.server.get_local_endpoint(ec).port();
  s.pump_timer = std::make_unique<asio::steady_timer>(s.server.get_io_service());
  s.schedule_pump();
  s.thread = std::thread([&s] {
    for (;;) {
      try {
        s.server.run();
        break;
      } catch (const std::exception& e) {
        s.log(std::string("server loop: ") + e.what());
        if (s.stopped.load()) break;
      }
    }
  });
}

FoxgloveServer::~FoxgloveServer() { stop(); }

int FoxgloveServer::port() const { return impl_->port; }

void FoxgloveServer::publish(std::vector<EncodedMessage> messages) {
  if (impl_->stopped.load() || messages.empty()) return;
  Impl* s = impl_.get();
  asio::post(s->server.get_io_service(), [s, m = std::move(messages)] { s->deliver(m); });
}

ServerStats FoxgloveServer::stats() const {
  std::lock_guard<std::mutex> lock(impl_->stats_mutex);
  return impl_->stats;
}

void FoxgloveServer::stop() {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.stop_mutex);
  if (s.stopped.exchange(true)) return;
  asio::post(s.server.get_io_service(), [&s] {
    websocketpp::lib::error_code ec;
    s.server.stop_listening(ec);
    s.pump_timer->cancel();
    for (auto& [hdl, c] : s.clients) s.server.close(hdl, websocketpp::close::status::going_away, "server stopping", ec);
  });
  // Give the close frames a moment, then end the loop whatever the clients do.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  s.server.stop();
  if (s.thread.joinable()) s.thread.join();
}

}  // namespace mapless::view
