// The progress display (progress_display.hpp): the plain line per event for logs, the redrawn
// terminal line (spinner, fields, elapsed time, cut to the width), and what ProgressDisplay
// writes in either mode.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "progress_display.hpp"

namespace springtune::client {
namespace {

using nlohmann::json;

const json kProgress = {
    {"harmonics", 3}, {"iteration", 12}, {"objective", 0.01234}, {"infeasibility", 0.0}};

TEST(ClientProgressPlain, StateLines) {
  EXPECT_EQ(PlainEventLine("state", {{"id", "j1"}, {"status", "running"}}), "state running");
  EXPECT_EQ(PlainEventLine("state", {{"id", "j1"},
                                     {"status", "failed"},
                                     {"error", {{"code", "time_limit"}, {"message", "too slow"}}}}),
            "state failed time_limit: too slow");
}

TEST(ClientProgressPlain, ProgressLine) {
  EXPECT_EQ(PlainEventLine("progress", kProgress),
            "harmonics 3 iteration 12 objective 1.234e-02 infeasibility 0.0e+00");
  EXPECT_EQ(PlainEventLine("progress", {{"iteration", 4}, {"objective", 2.5}}),
            "iteration 4 objective 2.500e+00");
}

TEST(ClientProgressPlain, UnknownEventsAndOddDataAreShownAsTheyCame) {
  EXPECT_EQ(PlainEventLine("hello", {{"a", 1}}), "hello {\"a\":1}");
  EXPECT_EQ(PlainEventLine("progress", "not json"), "progress \"not json\"");
  EXPECT_EQ(PlainEventLine("progress", json::object()), "progress {}");
}

TEST(ClientProgressTerminal, SpinnerFieldsAndElapsedSeconds) {
  JobProgress p;
  EXPECT_EQ(TerminalLine(p, 0, 0.04, 200), "| waiting  0.0 s");
  ApplyEvent(p, "state", {{"id", "j1"}, {"status", "running"}});
  ApplyEvent(p, "progress", kProgress);
  EXPECT_EQ(TerminalLine(p, 1, 4.25, 200),
            "/ running  4.2 s  harm 3  iter 12  obj 1.234e-02  infeas 0.0e+00");
  EXPECT_EQ(TerminalLine(p, 2, 4.25, 200)[0], '-');
  EXPECT_EQ(TerminalLine(p, 3, 4.25, 200)[0], '\\');
  EXPECT_EQ(TerminalLine(p, 4, 4.25, 200)[0], '|');
}

TEST(ClientProgressTerminal, FinalStateHasNoSpinnerAndKeepsTheLastProgress) {
  JobProgress p;
  ApplyEvent(p, "progress", kProgress);
  ApplyEvent(p, "progress", {{"iteration", 13}});  // a partial event updates what it has
  ApplyEvent(p, "state", {{"status", "succeeded"}});
  EXPECT_EQ(TerminalLine(p, 7, 61.0, 200),
            "succeeded  61.0 s  harm 3  iter 13  obj 1.234e-02  infeas 0.0e+00");
}

TEST(ClientProgressTerminal, FitsEightyColumnsEvenAfterAnHour) {
  JobProgress p;
  ApplyEvent(p, "state", {{"status", "running"}});
  ApplyEvent(p, "progress",
             {{"harmonics", 12},
              {"iteration", 12345},
              {"objective", -1.234e-2},
              {"infeasibility", 1e-300}});
  EXPECT_EQ(TerminalLine(p, 0, 3600.0, 80),
            "| running  3600.0 s  harm 12  iter 12345  obj -1.234e-02  infeas 1.0e-300");
}

TEST(ClientProgressTerminal, FieldsThatDoNotFitAreLeftOutWhole) {
  JobProgress p;
  ApplyEvent(p, "state", {{"status", "running"}});
  ApplyEvent(p, "progress", kProgress);
  EXPECT_EQ(TerminalLine(p, 0, 1.0, 34), "| running  1.0 s  harm 3  iter 12");
  EXPECT_EQ(TerminalLine(p, 0, 1.0, 33), "| running  1.0 s  harm 3");
  EXPECT_EQ(TerminalLine(p, 0, 1.0, 25), "| running  1.0 s  harm 3");
  EXPECT_EQ(TerminalLine(p, 0, 1.0, 24), "| running  1.0 s");
  EXPECT_EQ(TerminalLine(p, 0, 1.0, 6), "| run");  // even the state is cut to the width
}

TEST(ClientProgressDisplay, NotATerminalWritesOneLinePerEvent) {
  std::ostringstream out;
  {
    ProgressDisplay display(out, false);
    display.Note("submitted job j1");
    display.OnEvent("state", {{"status", "queued"}});
    display.OnEvent("progress", kProgress);
    display.OnEvent("state", {{"status", "succeeded"}});
    display.Finish();
    display.OnEvent("state", {{"status", "late"}});  // after Finish: nothing
  }
  EXPECT_EQ(out.str(),
            "submitted job j1\n"
            "state queued\n"
            "harmonics 3 iteration 12 objective 1.234e-02 infeasibility 0.0e+00\n"
            "state succeeded\n");
  EXPECT_EQ(out.str().find('\r'), std::string::npos);
}

TEST(ClientProgressDisplay, TerminalRedrawsOneLineAndEndsIt) {
  std::ostringstream out;
  {
    ProgressDisplay display(out, true, 200);
    display.OnEvent("state", {{"status", "running"}});
    display.OnEvent("progress", kProgress);
    display.OnEvent("state", {{"status", "failed"}});  // shorter than the line before
    display.Finish();
  }
  const std::string text = out.str();
  // Every draw starts with '\r'; the only newline is the last character.
  EXPECT_EQ(text.front(), '\r');
  EXPECT_EQ(text.find('\n'), text.size() - 1);
  const std::size_t last = text.rfind('\r');
  const std::string final_line = text.substr(last + 1, text.size() - last - 2);
  EXPECT_TRUE(std::regex_match(final_line,
                               std::regex(R"(failed  \d+\.\d s  harm 3  iter 12  obj 1\.234e-02  )"
                                          R"(infeas 0\.0e\+00 *)")))
      << final_line;
  // Each redraw covers the whole of the line before (blanks past a shorter text), so that no
  // stale characters stay on the terminal.
  std::vector<std::string> draws;
  for (std::size_t start = 0; (start = text.find('\r', start)) != std::string::npos;) {
    const std::size_t end = text.find_first_of("\r\n", start + 1);
    draws.push_back(text.substr(start + 1, end - start - 1));
    start = end;
  }
  ASSERT_GE(draws.size(), 3u);
  for (std::size_t i = 1; i < draws.size(); ++i) {
    const std::size_t previous_text = draws[i - 1].find_last_not_of(' ') + 1;
    EXPECT_GE(draws[i].size(), previous_text) << "draw " << i << ": " << draws[i];
  }
}

TEST(ClientProgressDisplay, TerminalNoteGoesAboveTheRedrawnLine) {
  std::ostringstream out;
  {
    ProgressDisplay display(out, true, 200);
    display.OnEvent("state", {{"status", "queued"}});
    display.Note("the stream broke; watching again");
    display.Finish();
  }
  const std::string text = out.str();
  const std::size_t note = text.find("the stream broke; watching again\n");
  ASSERT_NE(note, std::string::npos) << text;
  // The note starts a blanked line, and the progress line is drawn again after it.
  EXPECT_EQ(text[note - 1], '\r');
  EXPECT_NE(text.find("queued", note), std::string::npos);
}

}  // namespace
}  // namespace springtune::client
