// A driver's WebSocket against the real daemon, raw (Beast's client, no driver SDK), for what
// issue 18's attack run found: a hello in a binary frame was accepted (proto/DRIVERS.md: text
// frames only); a driver that broke the protocol stayed listed and dispatchable ~6 s; its
// `software` text went raw into the log (a `\n` forged a line); malformed messages logged one
// line each without a limit.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "daemon_process.hpp"

namespace springtune {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;
using nlohmann::json;
using springtune::testing::CountOccurrences;
using springtune::testing::DaemonProcess;
using springtune::testing::MakeTempDir;
using WebSocket = beast::websocket::stream<tcp::socket>;

json Hello(const std::string& name, const std::string& software = "") {
  json hello = {{"type", "hello"}, {"protocol", 1},     {"name", name},
                {"joints", 1},     {"actuator", "sea"}, {"springs", {{{"stiffness", 1}}}}};
  if (!software.empty()) hello["software"] = software;
  return hello;
}

class DriverConnectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = MakeTempDir("driver");
    daemon_ = std::make_unique<DaemonProcess>(data_);
    const std::string url = daemon_->Start({"--workers", "0"});
    port_ = static_cast<unsigned short>(std::stoi(url.substr(url.rfind(':') + 1)));
  }
  void TearDown() override {
    if (HasFailure()) std::cerr << daemon_->Log();
    daemon_.reset();
    std::filesystem::remove_all(data_);
  }
  std::unique_ptr<WebSocket> Connect() {
    auto ws = std::make_unique<WebSocket>(io_);
    ws->next_layer().connect({net::ip::make_address("127.0.0.1"), port_});
    ws->handshake("127.0.0.1", "/v1/drivers/connect");
    return ws;
  }
  // The next text message, or "" when the daemon closed the connection.
  static std::string Receive(WebSocket& ws) {
    beast::flat_buffer buffer;
    beast::error_code ec;
    ws.read(buffer, ec);
    if (ec) return "";
    return beast::buffers_to_string(buffer.data());
  }
  // GET /v1/drivers: the names listed.
  std::vector<std::string> Listed() {
    tcp::socket s(io_);
    s.connect({net::ip::make_address("127.0.0.1"), port_});
    http::request<http::empty_body> req(http::verb::get, "/v1/drivers", 11);
    req.set(http::field::host, "x");
    http::write(s, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(s, buffer, res);
    std::vector<std::string> names;
    for (const auto& d : json::parse(res.body())) names.push_back(d["name"]);
    return names;
  }

  net::io_context io_;
  std::string data_;
  unsigned short port_ = 0;
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(DriverConnectionTest, AHelloInABinaryFrameIsRejected) {
  auto ws = Connect();
  ws->binary(true);
  ws->write(net::buffer(Hello("arm1").dump()));
  const json answer = json::parse(Receive(*ws));
  EXPECT_EQ(answer["type"], "rejected");
  EXPECT_EQ(answer["code"], "invalid_hello");
  EXPECT_NE(answer["reason"].get<std::string>().find("binary"), std::string::npos);
  EXPECT_TRUE(Listed().empty());
}

TEST_F(DriverConnectionTest, ADriverThatBreaksTheProtocolIsDroppedAtOnce) {
  auto ws = Connect();
  ws->text(true);
  ws->write(net::buffer(Hello("arm1").dump()));
  ASSERT_EQ(json::parse(Receive(*ws))["type"], "welcome");
  ASSERT_EQ(Listed(), std::vector<std::string>{"arm1"});
  ws->write(net::buffer(std::string(R"({"type": "heartbeat", "state": "dancing"})")));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(Receive(*ws), "");  // closed by the daemon
  // At once, not when its heartbeats are missed (3 × 2 s by default).
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  // Gone from the registry as soon as the message is read, not 3 heartbeats later.
  EXPECT_TRUE(Listed().empty());
}

TEST_F(DriverConnectionTest, ClientTextIsEscapedInTheLogAndMalformedMessagesAreRateLimited) {
  {
    auto ws = Connect();
    ws->text(true);
    ws->write(net::buffer(Hello("arm1", "sim 1.0\n[info] job FAKE succeeded").dump()));
    ASSERT_EQ(json::parse(Receive(*ws))["type"], "welcome");
  }
  int sent = 0;
  for (int i = 0; i < 100; ++i) {
    try {  // the daemon closes each one: a reset now and then is no matter here
      auto ws = Connect();
      ws->text(true);
      ws->write(net::buffer(std::string("{\"type\": \"hello\", \"name\": \"x\n\"")));
      Receive(*ws);
      ++sent;
    } catch (const std::exception&) {
    }
  }
  // All but the odd reset: a session dropped mid-write freed the message under the write and
  // killed the daemon with a double free, after which every connect was refused.
  ASSERT_GE(sent, 90);
  ASSERT_TRUE(testing::IsAlive(daemon_->pid()));
  const std::string log = daemon_->Log();
  EXPECT_EQ(log.find("\n[info] job FAKE"), std::string::npos) << log;
  EXPECT_NE(log.find("sim 1.0\\x0a[info] job FAKE succeeded"), std::string::npos) << log;
  EXPECT_LE(CountOccurrences(log, "malformed message"), 10) << log;
  EXPECT_GE(CountOccurrences(log, "malformed message"), 1) << log;
}

}  // namespace
}  // namespace springtune
