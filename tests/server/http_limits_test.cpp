// The daemon's HTTP front over raw loopback sockets, where a client library would hide what
// is tested: pipelined requests answered in order, Expect: 100-continue, a malformed request,
// the 413 sent before a too-large body is read, the read timeout, and the connection cap; a
// finished job's document on the wire (issue 17): HEAD (GET's header, no body), ETag and 304,
// gzip that decodes (zlib) to the identity bytes; and what issue 18's attack run found:
// descriptor exhaustion (the accept loop backs off), the cap answered at once and counting
// WebSockets, event streams released when their peer goes, a bad upgrade answered 426, a token
// checked before 100 Continue.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <zlib.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "daemon_process.hpp"

namespace springtune {
namespace {

namespace net = boost::asio;
namespace http = boost::beast::http;
using tcp = net::ip::tcp;
using springtune::testing::CountOccurrences;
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
  void Start(const std::vector<std::string>& args, rlim_t descriptor_limit = 0) {
    daemon_ = std::make_unique<DaemonProcess>(data_);
    daemon_->descriptor_limit = descriptor_limit;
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
  // A GET /healthz on a new connection: what came back until the daemon closed it (or 5 s),
  // and how many seconds that took.
  std::pair<std::string, double> Probe() {
    auto probe = Open();
    net::write(probe, net::buffer(std::string("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")));
    const auto t0 = std::chrono::steady_clock::now();
    std::string answer = ReadAll(probe, std::chrono::seconds(5));
    return {std::move(answer),
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
  }
  // CPU seconds (user + system) the daemon has used so far.
  double CpuSeconds() const {
    std::ifstream stat("/proc/" + std::to_string(daemon_->pid()) + "/stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    std::istringstream rest(text.substr(text.rfind(')') + 2));
    std::string field;
    long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
      if (i == 14) utime = std::stoll(field);
      if (i == 15) stime = std::stoll(field);
    }
    return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
  }
  int OpenDescriptors() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e :
         std::filesystem::directory_iterator("/proc/" + std::to_string(daemon_->pid()) + "/fd")) {
      ++n;
    }
    return n;
  }
  // A WebSocket to /v1/drivers/connect, handshake done (no hello sent).
  std::unique_ptr<boost::beast::websocket::stream<tcp::socket>> Upgrade() {
    auto ws = std::make_unique<boost::beast::websocket::stream<tcp::socket>>(Open());
    ws->handshake("127.0.0.1", "/v1/drivers/connect");
    return ws;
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
  EXPECT_EQ(CountOccurrences(answer, "HTTP/1.1 200 OK"), 3) << answer;
  EXPECT_EQ(CountOccurrences(answer, "HTTP/1.1 404"), 1);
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

// Issue 18 item 1: with the descriptors used up, accept failed at once, in a loop (7.7 CPU-s
// in 6 s, 466,497 log lines). It must pause, log a few lines, and serve again once
// descriptors are free.
TEST_F(HttpLimitsTest, DescriptorExhaustionPausesTheAcceptLoopAndItRecovers) {
  Start({"--workers", "0"});
  const int used = OpenDescriptors();
  const rlimit limit{static_cast<rlim_t>(used + 4), static_cast<rlim_t>(used + 4)};
  ASSERT_EQ(prlimit(daemon_->pid(), RLIMIT_NOFILE, &limit, nullptr), 0) << std::strerror(errno);
  std::vector<tcp::socket> idle;
  idle.reserve(12);
  for (int i = 0; i < 12; ++i)
    idle.push_back(Open());  // beyond the limit: they wait in the backlog
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double cpu0 = CpuSeconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const double cpu = CpuSeconds() - cpu0;
  EXPECT_LT(cpu, 0.3) << "the accept loop spins";
  const std::string log = daemon_->Log();
  EXPECT_GE(CountOccurrences(log, "accept: "), 1) << log.substr(0, 2000);
  EXPECT_LE(CountOccurrences(log, "accept: "), 10) << "not rate-limited";
  idle.clear();  // the sessions close (read timeout or peer gone): descriptors free again
  std::string answer;
  for (int i = 0; i < 30 && answer.rfind("HTTP/1.1 200", 0) != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    auto probe = Open();
    net::write(probe, net::buffer(std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: "
                                              "close\r\n\r\n")));
    answer = ReadAll(probe, std::chrono::seconds(2));
  }
  EXPECT_EQ(answer.rfind("HTTP/1.1 200", 0), 0u) << answer;
}

// Issue 18 item 1: with 1024 descriptors and --max-connections 1024, 1100 connections made a
// probe time out instead of getting a 503: the cap was above what the descriptors allow. The
// daemon lowers it at start, so that beyond it there is a descriptor to answer with.
TEST_F(HttpLimitsTest, TheCapFitsTheDescriptorLimitSoAProbeIsAnsweredAtOnce) {
  Start({"--workers", "0"}, 64);
  EXPECT_NE(daemon_->Log().find("--max-connections 1024 lowered to"), std::string::npos);
  std::vector<tcp::socket> idle;
  idle.reserve(50);
  for (int i = 0; i < 50; ++i) idle.push_back(Open());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto [answer, waited] = Probe();
  EXPECT_EQ(answer.rfind("HTTP/1.1 503", 0), 0u) << answer;
  EXPECT_LT(waited, 3.0);
}

// Issue 18 item 1, the attack run's own reproducer, for the figure of the note: at an fd limit of
// 64, 100 idle connections made the daemon burn 7.7 CPU-s in 6 s and log 466,497 lines, and a
// probe timed out. Here: the CPU and the log over the same 6 s, and the probe's answer.
TEST_F(HttpLimitsTest, AHundredIdleConnectionsAtAnFdLimitOf64CostLittleCpuAndFewLogLines) {
  Start({"--workers", "0"}, 64);
  const std::size_t log0 = daemon_->Log().size();
  const double cpu0 = CpuSeconds();
  std::vector<tcp::socket> idle;
  idle.reserve(100);
  for (int i = 0; i < 100; ++i) idle.push_back(Open());
  std::this_thread::sleep_for(std::chrono::seconds(6));
  const double cpu = CpuSeconds() - cpu0;
  const std::string log = daemon_->Log().substr(log0);
  const int lines = CountOccurrences(log, "\n");
  const auto [answer, waited] = Probe();
  std::printf(
      "fault figure: fd limit 64, 100 idle connections: %.2f CPU-s in 6 s, %d log lines "
      "(%d of accept, %zu bytes), probe answered \"%s\" in %.2f s\n",
      cpu, lines, CountOccurrences(log, "accept: "), log.size(),
      answer.substr(0, answer.find('\r')).c_str(), waited);
  EXPECT_LT(cpu, 0.5) << "the accept loop spins";
  // A few rate-limited accept lines, and at most one access line per connection refused.
  EXPECT_LE(CountOccurrences(log, "accept: "), 10) << log.substr(0, 2000);
  EXPECT_LE(lines, 120) << log.substr(0, 2000);
  // Answered, not timed out: 503 over the lowered cap, 200 if idle ones were let go meanwhile.
  EXPECT_TRUE(answer.rfind("HTTP/1.1 503", 0) == 0 || answer.rfind("HTTP/1.1 200", 0) == 0)
      << answer;
  EXPECT_LT(waited, 3.0);
}

// Issue 18 item 1: a connection over the cap held its socket until it sent a request or timed
// out; now it is answered and closed at once, without sending anything.
TEST_F(HttpLimitsTest, AConnectionOverTheCapIsAnsweredAndClosedAtOnce) {
  Start({"--workers", "0", "--max-connections", "1", "--read-timeout", "30"});
  auto a = Open();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto b = Open();
  const auto t0 = std::chrono::steady_clock::now();
  const std::string refused = ReadAll(b, std::chrono::seconds(5));
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(refused.rfind("HTTP/1.1 503", 0), 0u) << refused;
  EXPECT_NE(refused.find("X-Request-Id"), std::string::npos);
  EXPECT_LT(waited, 3.0);  // closed by the daemon, not at the read timeout
}

// Issue 18 item 1: 120 upgrades passed a cap of 50; a WebSocket holds a socket like any other.
TEST_F(HttpLimitsTest, WebSocketsCountTowardsTheCap) {
  Start({"--workers", "0", "--max-connections", "2"});
  auto w1 = Upgrade();
  auto w2 = Upgrade();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto c = Open();
  net::write(c, net::buffer(std::string("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")));
  const std::string refused = ReadAll(c, std::chrono::seconds(5));
  EXPECT_EQ(refused.rfind("HTTP/1.1 503", 0), 0u) << refused;
  w1->next_layer().close();
  w2->next_layer().close();
  std::string answer;
  for (int i = 0; i < 20 && answer.rfind("HTTP/1.1 200", 0) != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    auto probe = Open();
    net::write(probe, net::buffer(std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: "
                                              "close\r\n\r\n")));
    answer = ReadAll(probe, std::chrono::seconds(2));
  }
  EXPECT_EQ(answer.rfind("HTTP/1.1 200", 0), 0u) << "the closed WebSockets were not released";
}

// Issue 18 item 6: a closed /v1/events client held its socket until the 15 s keep-alive write.
TEST_F(HttpLimitsTest, AClosedEventStreamIsReleasedAtOnce) {
  Start({"--workers", "0", "--max-connections", "2"});
  {
    auto sse = Open();
    net::write(sse, net::buffer(std::string("GET /v1/events HTTP/1.1\r\nHost: x\r\n\r\n")));
    char buffer[512];
    const std::size_t n = sse.read_some(net::buffer(buffer));
    ASSERT_EQ(std::string(buffer, n).rfind("HTTP/1.1 200", 0), 0u);
  }  // closed by the client
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto a = Open();
  auto b = Open();
  const std::string get = "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  net::write(a, net::buffer(get));
  net::write(b, net::buffer(get));
  EXPECT_EQ(ReadAll(a, std::chrono::seconds(3)).rfind("HTTP/1.1 200", 0), 0u);
  const std::string second = ReadAll(b, std::chrono::seconds(3));
  EXPECT_EQ(second.rfind("HTTP/1.1 200", 0), 0u) << second;
}

// Issue 18 item 6: an upgrade request without a valid handshake got an empty 200 (Upgrade
// only) or Beast's plain-text 400 (with Connection: Upgrade): now the JSON 426 with its id.
TEST_F(HttpLimitsTest, ABadWebSocketUpgradeIs426WithAnErrorDocument) {
  Start({"--workers", "0"});
  for (const std::string& headers :
       {std::string("Upgrade: websocket\r\n"),
        std::string("Connection: Upgrade\r\nUpgrade: websocket\r\n"),
        std::string("Connection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Key: "
                    "dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 8\r\n")}) {
    auto s = Open();
    net::write(s,
               net::buffer("GET /v1/drivers/connect HTTP/1.1\r\nHost: x\r\n" + headers + "\r\n"));
    const std::string answer = ReadAll(s, std::chrono::seconds(3));
    EXPECT_EQ(answer.rfind("HTTP/1.1 426", 0), 0u) << headers << answer;
    EXPECT_NE(answer.find("\"code\":\"upgrade_required\""), std::string::npos) << answer;
    EXPECT_NE(answer.find("X-Request-Id: "), std::string::npos) << answer;
  }
}

// Issue 18 item 6: 100 Continue invited the body before the token was checked.
TEST_F(HttpLimitsTest, ExpectContinueWithoutATokenIs401BeforeTheBody) {
  const std::string tokens = data_ + "/tokens";
  std::ofstream(tokens) << "lab-token submit\n";
  Start({"--workers", "0", "--tokens", tokens});
  auto s = Open();
  net::write(s, net::buffer(std::string("POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: "
                                        "application/json\r\nExpect: 100-continue\r\n"
                                        "Content-Length: 5000\r\n\r\n")));
  const std::string answer = ReadAll(s, std::chrono::seconds(3));
  EXPECT_EQ(answer.rfind("HTTP/1.1 401", 0), 0u) << answer;
  EXPECT_EQ(answer.find("100 Continue"), std::string::npos) << answer;
}

std::string Gunzip(const std::string& in) {
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  std::string out(in.size() * 50 + 1024, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  inflateEnd(&z);
  return out;
}

class JobDocumentWireTest : public HttpLimitsTest {
 protected:
  // One request on `s`, its answer read with Beast (a HEAD's answer has no body to read).
  http::response<http::string_body> Ask(tcp::socket& s, http::verb verb, const std::string& target,
                                        const std::map<std::string, std::string>& headers = {},
                                        const std::string& body = "") {
    http::request<http::string_body> req(verb, target, 11);
    req.set(http::field::host, "x");
    for (const auto& [name, value] : headers) req.set(name, value);
    if (!body.empty()) {
      req.set(http::field::content_type, "application/json");
      req.body() = body;
      req.prepare_payload();
    }
    http::write(s, req);
    http::response_parser<http::string_body> parser;
    parser.body_limit(16 << 20);
    parser.skip(verb == http::verb::head);
    http::read(s, buffer_, parser);
    return parser.release();
  }
  boost::beast::flat_buffer buffer_;
};

TEST_F(JobDocumentWireTest, HeadEtagAndGzipOfAFinishedJob) {
  Start({"--workers", "1"});
  auto s = Open();
  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j1.json");
  std::stringstream task;
  task << in.rdbuf();
  const auto posted = Ask(s, http::verb::post, "/v1/jobs", {}, task.str());
  ASSERT_EQ(posted.result_int(), 202u) << posted.body();
  const std::string location(posted[http::field::location]);
  ASSERT_EQ(location.rfind("/v1/jobs/", 0), 0u);
  http::response<http::string_body> got;
  for (int i = 0; i < 300; ++i) {  // 30 s at most
    got = Ask(s, http::verb::get, location);
    if (got.body().find("\"status\":\"succeeded\"") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_NE(got.body().find("\"status\":\"succeeded\""), std::string::npos) << got.body();
  const std::string etag(got[http::field::etag]);
  ASSERT_FALSE(etag.empty());
  EXPECT_EQ(got[http::field::content_length], std::to_string(got.body().size()));

  // HEAD: the same header, the body's length, and no body (the next answer on the connection
  // parses, so none was sent).
  const auto head = Ask(s, http::verb::head, location);
  EXPECT_EQ(head.result_int(), 200u);
  EXPECT_EQ(head[http::field::content_length], std::to_string(got.body().size()));
  EXPECT_EQ(head[http::field::etag], etag);
  const auto again = Ask(s, http::verb::get, location);
  EXPECT_EQ(again.body(), got.body());  // from the cache now: the same bytes

  const auto same = Ask(s, http::verb::get, location, {{"If-None-Match", etag}});
  EXPECT_EQ(same.result_int(), 304u);
  EXPECT_TRUE(same.body().empty());

  const auto zipped = Ask(s, http::verb::get, location, {{"Accept-Encoding", "gzip"}});
  EXPECT_EQ(zipped.result_int(), 200u);
  EXPECT_EQ(zipped[http::field::content_encoding], "gzip");
  EXPECT_EQ(Gunzip(zipped.body()), got.body());

  EXPECT_EQ(Ask(s, http::verb::head, "/healthz").result_int(), 200u);
}

}  // namespace
}  // namespace springtune
