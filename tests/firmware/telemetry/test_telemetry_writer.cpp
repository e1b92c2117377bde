// The telemetry writer end to end: files in a temporary directory, errors naming the file, drops
// reported, the writer thread's scheduling policy.
#include "telemetry/telemetry_writer.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace sonoservo::telemetry {
namespace {

// A fresh directory under the test temp dir, removed with its files at the end.
struct TempDir {
  std::string path;
  std::vector<std::string> files;
  TempDir() {
    std::string tmpl = ::testing::TempDir() + "sonoservo-tlm-XXXXXX";
    if (mkdtemp(tmpl.data()) != nullptr) path = tmpl;
  }
  std::string file(const std::string& name) {
    files.push_back(path + "/" + name);
    return files.back();
  }
  ~TempDir() {
    for (const auto& f : files) std::remove(f.c_str());
    if (!path.empty()) rmdir(path.c_str());
  }
};

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(f, l)) lines.push_back(l);
  return lines;
}

CycleSample sample(std::uint64_t i) {
  CycleSample s;
  s.cycle = i;
  s.time_ns = static_cast<std::int64_t>(i) * 1'000'000;
  s.mode = protocol::Mode::kIdle;
  s.n_joints = 3;
  s.q = {0.1 * static_cast<double>(i), 2.0, 3.0};
  return s;
}

TelemetryWriterConfig config(TempDir& d) {
  TelemetryWriterConfig c;
  c.telemetry_path = d.file("telemetry.csv");
  c.log_path = d.file("ctl.log");
  c.layout.n_joints = 3;
  c.layout.unit = {JointUnit::kMillimetre, JointUnit::kMillimetre, JointUnit::kMillimetre};
  c.poll_period_ns = 1'000'000;
  return c;
}

TEST(TelemetryWriter, WritesHeaderRowsAndLogLinesThroughItsThread) {
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  TelemetryWriterConfig cfg = config(dir);
  TelemetryWriter w(cfg);
  std::string err;
  ASSERT_TRUE(w.open(err)) << err;
  ASSERT_TRUE(w.start(err)) << err;
  EXPECT_TRUE(w.log(event::startup(0, 3, 1'000'000, false)));
  // 3000 samples through a 8192 ring with the thread draining: nothing may be lost.
  for (std::uint64_t i = 0; i < 3000; ++i) {
    ASSERT_TRUE(w.push_sample(sample(i)));
    if (i % 500 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(w.log(event::mode_change(1, protocol::Mode::kOff, protocol::Mode::kEnabling)));
  EXPECT_TRUE(w.log(event::shutdown(3'000'000'000, 3000, 0)));
  const TelemetryStats st = w.stop();
  EXPECT_EQ(st.samples_written, 3000U);
  EXPECT_EQ(st.events_written, 3U);
  EXPECT_EQ(st.samples_dropped, 0U);
  EXPECT_EQ(st.events_dropped, 0U);
  EXPECT_EQ(st.write_errors, 0U);
  EXPECT_TRUE(st.error.empty()) << st.error;

  const auto csv = read_lines(cfg.telemetry_path);
  ASSERT_EQ(csv.size(), 3001U);
  EXPECT_EQ(csv[0] + "\n", csv_header(cfg.layout));
  EXPECT_NE(csv[0].find("q_0_mm"), std::string::npos);
  EXPECT_NE(csv[0].find("wake_latency_ns"), std::string::npos);
  for (std::uint64_t i = 0; i < 3000; i += 499) {
    EXPECT_EQ(csv[i + 1] + "\n", csv_row(sample(i), cfg.layout)) << i;
  }
  const auto log = read_lines(cfg.log_path);
  ASSERT_EQ(log.size(), 3U);
  EXPECT_EQ(log[0], "0.000000000 info startup joints=3 period_ns=1000000 realtime=no");
  EXPECT_EQ(log[1], "0.000000001 info mode-change from=off to=enabling");
  EXPECT_EQ(log[2], "3.000000000 info shutdown cycles=3000 overruns=0");
  EXPECT_NE(summary(st).find("3000 samples, 3 events written"), std::string::npos);
}

TEST(TelemetryWriter, NotesReachTheLogFileInOrder) {
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  TelemetryWriterConfig cfg = config(dir);
  TelemetryWriter w(cfg);
  std::string err;
  ASSERT_TRUE(w.open(err)) << err;
  auto note = [](std::int64_t t, Severity sev, const std::string& text) {
    TextNote n;
    n.time_ns = t;
    n.severity = sev;
    n.size = static_cast<std::uint8_t>(std::min(text.size(), n.text.size()));
    std::copy_n(text.begin(), n.size, n.text.begin());
    return n;
  };
  EXPECT_TRUE(w.note(note(2'000'000, Severity::kInfo, "bus: 3 drives operational")));
  // Longer than the note holds: cut at its capacity.
  EXPECT_TRUE(w.note(note(3'000'000, Severity::kError, std::string(200, 'x'))));
  const TelemetryStats st = w.stop();  // drains on this thread (never started)
  EXPECT_EQ(st.events_written, 2U);
  const auto log = read_lines(cfg.log_path);
  ASSERT_EQ(log.size(), 2U);
  EXPECT_EQ(log[0], "0.002000000 info note bus: 3 drives operational");
  EXPECT_EQ(log[1], "0.003000000 error note " + std::string(TextNote{}.text.size(), 'x'));
}

TEST(TelemetryWriter, FullRingsCountDropsAndTheLogSaysSo) {
  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  TelemetryWriterConfig cfg = config(dir);
  cfg.sample_capacity = 16;
  cfg.event_capacity = 4;
  TelemetryWriter w(cfg);
  EXPECT_EQ(w.sample_capacity(), 16U);
  std::string err;
  ASSERT_TRUE(w.open(err)) << err;
  // Not started: nothing drains, so the rings fill up.
  int accepted = 0;
  for (std::uint64_t i = 0; i < 20; ++i) accepted += w.push_sample(sample(i)) ? 1 : 0;
  EXPECT_EQ(accepted, 16);
  for (int i = 0; i < 6; ++i) w.log(event::overrun(i, 10, 1, 1));
  const TelemetryStats st = w.stop();  // drains on this thread
  EXPECT_EQ(st.samples_written, 16U);
  EXPECT_EQ(st.samples_dropped, 4U);
  EXPECT_EQ(st.events_written, 4U);
  EXPECT_EQ(st.events_dropped, 2U);
  EXPECT_EQ(read_lines(cfg.telemetry_path).size(), 17U);  // header + the 16 kept, in order
  EXPECT_EQ(read_lines(cfg.telemetry_path)[16].rfind("15000000,15,", 0), 0U);
  const auto log = read_lines(cfg.log_path);
  ASSERT_EQ(log.size(), 5U);
  EXPECT_NE(log[4].find("warning ring-full samples_dropped=4 events_dropped=2"), std::string::npos)
      << log[4];
  EXPECT_NE(summary(st).find("4 samples, 2 events dropped (ring full)"), std::string::npos);
}

TEST(TelemetryWriter, UnwritablePathGivesAnErrorNamingTheFile) {
  TelemetryWriterConfig cfg;
  cfg.telemetry_path = "/nonexistent-sonoservo-dir/telemetry.csv";
  TelemetryWriter w(cfg);
  std::string err;
  EXPECT_FALSE(w.open(err));
  EXPECT_NE(err.find("telemetry file '/nonexistent-sonoservo-dir/telemetry.csv'"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("No such file or directory"), std::string::npos) << err;
  EXPECT_FALSE(w.start(err));  // no start without a successful open
  EXPECT_NE(err.find("open()"), std::string::npos) << err;

  TempDir dir;
  ASSERT_FALSE(dir.path.empty());
  TelemetryWriterConfig cfg2;
  cfg2.telemetry_path = dir.file("ok.csv");
  cfg2.log_path = dir.path;  // a directory: cannot be opened for writing
  TelemetryWriter w2(cfg2);
  EXPECT_FALSE(w2.open(err));
  EXPECT_NE(err.find("log file '" + dir.path + "'"), std::string::npos) << err;
  EXPECT_NE(err.find("Is a directory"), std::string::npos) << err;
}

TEST(TelemetryWriter, EitherFileIsOptional) {
  TelemetryWriterConfig cfg;  // no files at all
  TelemetryWriter w(cfg);
  std::string err;
  ASSERT_TRUE(w.open(err)) << err;
  ASSERT_TRUE(w.start(err)) << err;
  EXPECT_TRUE(w.push_sample(sample(1)));
  EXPECT_TRUE(w.log(event::session_opened(0, 1)));
  const TelemetryStats st = w.stop();
  EXPECT_EQ(st.samples_written, 1U);  // taken from the ring, nowhere to write
  EXPECT_EQ(st.events_written, 1U);
  EXPECT_EQ(st.write_errors, 0U);
  const TelemetryStats again = w.stop();  // idempotent
  EXPECT_EQ(again.samples_written, 1U);
}

TEST(TelemetryWriter, ThreadIsSchedOther) {
  TelemetryWriterConfig cfg;
  cfg.poll_period_ns = 1'000'000;
  // Where permitted, make the creating thread SCHED_FIFO first: the writer must still not be.
  sched_param fifo{};
  fifo.sched_priority = 1;
  const bool made_fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) == 0;
  std::printf("creating thread is %s\n",
              made_fifo ? "SCHED_FIFO 1" : "SCHED_OTHER (SCHED_FIFO not permitted here)");
  TelemetryWriter w(cfg);
  std::string err;
  const bool opened = w.open(err);
  const bool started = opened && w.start(err);
  if (made_fifo) {
    sched_param other{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &other);
  }
  ASSERT_TRUE(started) << err;
  // Bounded wait for the thread to report its policy (it does so first thing).
  for (int i = 0; i < 5000 && w.thread_policy() < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(w.thread_policy(), SCHED_OTHER);
  w.stop();
}

}  // namespace
}  // namespace sonoservo::telemetry
