// The daemon's HTTP front over raw loopback sockets, where a client library would hide what
// is tested: pipelined requests answered in order, Expect: 100-continue, a malformed request,
// the 413 sent before a too-large body is read, the read timeout, and the connection cap.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <chrono>
#include <filesystem>
#include <string>

#include "daemon_process.hpp"

namespace springtune {
namespace {

namespace net = boost::asio;
using tcp = net::ip::tcp;
using springtune::testing::DaemonProcess;
using springtune::testing::MakeTempDir;

class HttpLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override { data_ = MakeTempDir("http"); }
  void TearDown() override {
    if (HasFailure() && daemon_) std::cerr << daemon_->Log();
    daemon_.reset();
    std::filesystem::remove_all(data_);
  }
  void Start(const std::vector<std::string>& args) {
    daemon_ = std::make_unique<DaemonProcess>(data_);
    const std::string url = daemon_->Start(args);
    port_ = static_cast<unsigned short>(std::stoi(url.substr(url.rfind(':') + 1)));
  }
  tcp::socket Open() {
    tcp::socket s(io_);
    s.connect({net::ip::make_address("127.0.0.1"), port_});
    return s;
  }
  // Everything the peer sends until it closes, or until `timeout`.
  static std::string ReadAll(tcp::socket& s, std::chrono::milliseconds timeout) {
    std::string out;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    s.non_blocking(true);
    char buffer[4096];
    while (std::chrono::steady_clock::now() < deadline) {
      boost::system::error_code ec;
      const std::size_t n = s.read_some(net::buffer(buffer), ec);
      if (ec == net::error::would_block) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      if (ec) break;
      out.append(buffer, n);
    }
    return out;
  }
  static int Count(const std::string& text, const std::string& what) {
    int n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  }

  net::io_context io_;
  std::string data_;
  unsigned short port_ = 0;
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(HttpLimitsTest, PipelinedRequestsAreAnsweredInOrder) {
  Start({"--workers", "0"});
  auto s = Open();
  const std::string get = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
  const std::string last = "GET /v1/jobs/none HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  net::write(s, net::buffer(get + get + get + last));
  const std::string answer = ReadAll(s, std::chrono::seconds(5));
  EXPECT_EQ(Count(answer, "HTTP/1.1 200 OK"), 3) << answer;
  EXPECT_EQ(Count(answer, "HTTP/1.1 404"), 1);
  EXPECT_GT(answer.rfind("HTTP/1.1 404"), answer.rfind("HTTP/1.1 200"));
}

TEST_F(HttpLimitsTest, ExpectContinueIsAnsweredBeforeTheBody) {
  Start({"--workers", "0"});
  auto s = Open();
  const std::string body = "{\"robot\": 1}";
  net::write(s, net::buffer("POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: application/json"
                            "\r\nExpect: 100-continue\r\nConnection: close\r\nContent-Length: " +
                            std::to_string(body.size()) + "\r\n\r\n"));
  char buffer[256];
  const std::size_t n = s.read_some(net::buffer(buffer));
  EXPECT_EQ(std::string(buffer, n).rfind("HTTP/1.1 100 Continue", 0), 0u);
  net::write(s, net::buffer(body));
  const std::string answer = ReadAll(s, std::chrono::seconds(5));
  EXPECT_NE(answer.find("HTTP/1.1 400"), std::string::npos) << answer;
  EXPECT_NE(answer.find("\"path\":\"/robot\""), std::string::npos) << answer;
}

TEST_F(HttpLimitsTest, ATooLargeBodyIsRefusedFromItsHeaderAndAMalformedRequestIs400) {
  Start({"--workers", "0", "--max-body", "2048"});
  auto s = Open();
  net::write(s, net::buffer(std::string("POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: "
                                        "999999\r\n\r\n")));
  const std::string answer = ReadAll(s, std::chrono::seconds(5));
  EXPECT_EQ(answer.rfind("HTTP/1.1 413", 0), 0u) << answer;
  EXPECT_NE(answer.find("payload_too_large"), std::string::npos);
  auto m = Open();
  net::write(m, net::buffer(std::string("NOT HTTP AT ALL\r\n\r\n")));
  const std::string bad = ReadAll(m, std::chrono::seconds(5));
  EXPECT_EQ(bad.rfind("HTTP/1.1 400", 0), 0u) << bad;
  EXPECT_NE(bad.find("bad_request"), std::string::npos);
}

TEST_F(HttpLimitsTest, AnIdleConnectionIsClosedAfterTheReadTimeout) {
  Start({"--workers", "0", "--read-timeout", "0.3"});
  auto s = Open();
  const auto t0 = std::chrono::steady_clock::now();
  const std::string answer = ReadAll(s, std::chrono::seconds(5));
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(answer.empty());
  EXPECT_GT(waited, 0.25);
  EXPECT_LT(waited, 3.0);  // closed by the daemon, not by ReadAll's own limit
}

TEST_F(HttpLimitsTest, ConnectionsBeyondTheCapGet503) {
  Start({"--workers", "0", "--max-connections", "2"});
  auto a = Open();
  auto b = Open();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // both accepted
  auto c = Open();
  net::write(c, net::buffer(std::string("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")));
  const std::string refused = ReadAll(c, std::chrono::seconds(5));
  EXPECT_EQ(refused.rfind("HTTP/1.1 503", 0), 0u) << refused;
  EXPECT_NE(refused.find("Retry-After: 1"), std::string::npos);
  net::write(a, net::buffer(std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: "
                                        "close\r\n\r\n")));
  EXPECT_EQ(ReadAll(a, std::chrono::seconds(5)).rfind("HTTP/1.1 200", 0), 0u);
}

}  // namespace
}  // namespace springtune
