// SseParser (sse.hpp) against the WHATWG rules: the same events however the bytes are split,
// multi-line data, comments, every line end, fields without a value, and the limits.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "springtune/client/sse.hpp"

namespace springtune::client {
namespace {

struct Seen {
  std::string type;
  std::string data;
  std::string id;
  bool operator==(const Seen& o) const { return type == o.type && data == o.data && id == o.id; }
};

std::ostream& operator<<(std::ostream& os, const Seen& s) {
  return os << "{" << s.type << ", \"" << s.data << "\", " << s.id << "}";
}

// Feeds `pieces` one after the other to a fresh parser.
std::vector<Seen> ParsePieces(const std::vector<std::string>& pieces) {
  SseParser parser;
  std::vector<Seen> seen;
  for (const std::string& piece : pieces) {
    parser.Feed(piece, [&](const SseEvent& e) {
      seen.push_back({e.type, e.data, e.id});
      return true;
    });
  }
  return seen;
}

std::vector<Seen> Parse(const std::string& text) { return ParsePieces({text}); }

// The daemon's stream as API.md describes it, with CRLF, a keep-alive, multi-line data and a
// BOM, to split in every way.
const std::string kStream =
    "\xEF\xBB\xBF"
    "event: state\r\n"
    "data: {\"id\": \"j1\", \"status\": \"queued\"}\r\n"
    "\r\n"
    ": keep-alive\r\n"
    "\r\n"
    "event: progress\n"
    "data: {\"harmonics\": 1,\n"
    "data:  \"iteration\": 2}\n"
    "\n"
    "id: 7\r"
    "event:state\r"
    "data:{\"status\": \"succeeded\"}\r"
    "\r";

const std::vector<Seen> kExpected = {
    {"state", "{\"id\": \"j1\", \"status\": \"queued\"}", ""},
    {"progress", "{\"harmonics\": 1,\n \"iteration\": 2}", ""},
    {"state", "{\"status\": \"succeeded\"}", "7"},
};

TEST(ClientSse, ParsesTheWholeStream) { EXPECT_EQ(Parse(kStream), kExpected); }

TEST(ClientSse, SameEventsWhereverTheStreamIsCutInTwo) {
  for (std::size_t cut = 0; cut <= kStream.size(); ++cut) {
    EXPECT_EQ(ParsePieces({kStream.substr(0, cut), kStream.substr(cut)}), kExpected)
        << "cut at " << cut;
  }
}

TEST(ClientSse, SameEventsWhereverTheStreamIsCutInThree) {
  for (std::size_t a = 0; a <= kStream.size(); ++a) {
    for (std::size_t b = a; b <= kStream.size(); ++b) {
      ASSERT_EQ(ParsePieces({kStream.substr(0, a), kStream.substr(a, b - a), kStream.substr(b)}),
                kExpected)
          << "cuts at " << a << " and " << b;
    }
  }
}

TEST(ClientSse, SameEventsFedOneByteAtATime) {
  std::vector<std::string> bytes;
  for (const char c : kStream) bytes.emplace_back(1, c);
  EXPECT_EQ(ParsePieces(bytes), kExpected);
}

TEST(ClientSse, CrLfSplitBetweenCrAndLfIsOneLineEnd) {
  // Were the LF a second line end, it would be a blank line and dispatch "a" early, without b.
  EXPECT_EQ(ParsePieces({"data: a\r", "\ndata: b\r\n\r\n"}),
            (std::vector<Seen>{{"message", "a\nb", ""}}));
}

TEST(ClientSse, CommentsAreNotEvents) {
  SseParser parser;
  int events = 0;
  parser.Feed(": keep-alive\n\n:\n\n: x\r\n\r\n", [&](const SseEvent&) {
    ++events;
    return true;
  });
  EXPECT_EQ(events, 0);
  EXPECT_EQ(parser.comments(), 3u);
}

TEST(ClientSse, EventWithoutDataIsNotDispatchedAndItsTypeIsForgotten) {
  EXPECT_EQ(Parse("event: state\n\ndata: x\n\n"), (std::vector<Seen>{{"message", "x", ""}}));
}

TEST(ClientSse, FieldRulesOfTheSpec) {
  // No colon: the whole line is the field name, the value empty; only one space is dropped;
  // unknown fields and retry are ignored; an empty data line still counts.
  EXPECT_EQ(Parse("data\n\n"), (std::vector<Seen>{{"message", "", ""}}));
  EXPECT_EQ(Parse("data:  two spaces\n\n"), (std::vector<Seen>{{"message", " two spaces", ""}}));
  EXPECT_EQ(Parse("data: a\ndata:\ndata: b\n\n"), (std::vector<Seen>{{"message", "a\n\nb", ""}}));
  EXPECT_EQ(Parse("retry: 10\nfoo: bar\ndata: x\n\n"), (std::vector<Seen>{{"message", "x", ""}}));
  EXPECT_EQ(Parse("data: a: b\n\n"), (std::vector<Seen>{{"message", "a: b", ""}}));
  EXPECT_EQ(Parse("Data: x\n\n"), std::vector<Seen>{});  // field names are case-sensitive
}

TEST(ClientSse, IdPersistsAcrossEvents) {
  EXPECT_EQ(
      Parse("id: 1\ndata: a\n\ndata: b\n\nid\ndata: c\n\n"),
      (std::vector<Seen>{{"message", "a", "1"}, {"message", "b", "1"}, {"message", "c", ""}}));
}

TEST(ClientSse, UnterminatedEventAtTheEndIsDiscarded) {
  EXPECT_EQ(Parse("data: a\n\ndata: b\n"), (std::vector<Seen>{{"message", "a", ""}}));
  EXPECT_EQ(Parse("data: a\n\ndata: b"), (std::vector<Seen>{{"message", "a", ""}}));
}

TEST(ClientSse, BomOnlyAtTheStart) {
  EXPECT_EQ(Parse("\xEF\xBB\xBF"
                  "data: a\n\n"),
            (std::vector<Seen>{{"message", "a", ""}}));
  // A BOM later is part of the line: "\xEF\xBB\xBFdata" is an unknown field.
  EXPECT_EQ(Parse("data: a\n\n\xEF\xBB\xBF"
                  "data: b\n\n"),
            (std::vector<Seen>{{"message", "a", ""}}));
}

TEST(ClientSse, HandlerStopsTheParser) {
  SseParser parser;
  int events = 0;
  const auto handler = [&](const SseEvent&) {
    ++events;
    return false;
  };
  EXPECT_EQ(parser.Feed("data: a\n\ndata: b\n\n", handler), SseParser::Status::kStopped);
  EXPECT_EQ(parser.Feed("data: c\n\n", handler), SseParser::Status::kStopped);
  EXPECT_EQ(events, 1);
}

TEST(ClientSse, LineOrEventBeyondTheLimitStops) {
  const auto never = [](const SseEvent&) {
    ADD_FAILURE() << "no event expected";
    return true;
  };
  SseParser line(16);
  EXPECT_EQ(line.Feed("data: " + std::string(64, 'x'), never), SseParser::Status::kTooLong);
  SseParser event(16);
  EXPECT_EQ(event.Feed("data: 123456\ndata: 123456\ndata: 1", never), SseParser::Status::kTooLong);
  SseParser fits(16);
  EXPECT_EQ(fits.Feed("data: 12345\n\n", [](const SseEvent&) { return true; }),
            SseParser::Status::kOk);
}

}  // namespace
}  // namespace springtune::client
