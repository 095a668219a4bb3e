// The lab key (messaging/bus auth.h) on a MemoryBus with FakeClocks: a signed
// message is accepted; a forged, truncated, unsigned or replayed one is
// dropped as unauthenticated (or duplicate); an unsigned e-stop ENGAGE is
// obeyed, an unsigned RESET is not; key files are checked; the key's bytes
// never reach a log line or an error message. Also the bit-flipping mutator
// of grtc-bus-fuzz --mutate.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "grtc/common/clock.h"
#include "grtc/common/errors.h"
#include "grtc/fuzz/mutator.h"
#include "grtc/messaging/auth.h"
#include "grtc/messaging/bus.h"
#include "grtc/messaging/channels.h"
#include "grtc/messaging/memory_bus.h"
#include "grtc_msgs/estop_t.hpp"
#include "grtc_msgs/worker_heartbeat_t.hpp"

namespace grtc::msg {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;
using Heartbeat = grtc_msgs::worker_heartbeat_t;
using Estop = grtc_msgs::estop_t;

constexpr const char* kHex = "00112233445566778899aabbccddeeff0123456789abcdeffedcba9876543210";

std::array<uint8_t, kKeyBytes> keyBytes(uint8_t first) {
  std::array<uint8_t, kKeyBytes> b{};
  for (size_t i = 0; i < b.size(); ++i) b[i] = static_cast<uint8_t>(first + 7 * i);
  return b;
}

/// A key made of `first`, `first` + 7, ... and the default window.
BusAuth authWith(uint8_t first) {
  BusAuth auth;
  auth.key = std::make_shared<const LabKey>(LabKey::fromBytes(keyBytes(first)));
  return auth;
}

Heartbeat heartbeat(const std::string& worker_id) {
  Heartbeat m{};
  m.worker_id = worker_id;
  m.host = "host";
  m.pid = 42;
  return m;
}

/// Every log line of the test, in `text()`.
class LogCapture {
 public:
  LogCapture() : previous_(spdlog::default_logger()) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out_);
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
    spdlog::set_level(spdlog::level::trace);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
  std::shared_ptr<spdlog::logger> previous_;
};

/// A signing sender and a checking receiver of heartbeats, each with its own
/// clock; every datagram on the bus is also kept in `wire`.
class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    raw_ = std::make_shared<MemoryBus>();
    tap_ = raw_->subscribe("GRTC_.*", [this](const RawMessage& m) {
      wire_.push_back({std::string(m.channel), Bytes(static_cast<const uint8_t*>(m.data),
                                                     static_cast<const uint8_t*>(m.data) + m.size)});
    });
    sender_ = std::make_unique<Bus>(raw_, "worker-a", sender_clock_, authWith(1));
    restartReceiver();
  }
  /// A fresh receiving Bus (a restarted node: its de-duplication forgotten).
  void restartReceiver(BusAuth auth = authWith(1)) {
    subs_.clear();
    receiver_ = std::make_unique<Bus>(raw_, "coordinator", receiver_clock_, std::move(auth));
    subs_.push_back(receiver_->subscribe<Heartbeat>(channel::kWorkerHeartbeat,
                                                    [this](const Heartbeat& m) { heard_.push_back(m.worker_id); }));
    subs_.push_back(receiver_->subscribe<Estop>(channel::kEstop, [this](const Estop& m) { estops_.push_back(m.command); }));
  }
  void drain() { raw_->handleAll(); }
  ChannelCounts counts(const char* channel = channel::kWorkerHeartbeat) { return receiver_->counts()[channel]; }
  /// Publishes raw bytes on `channel` and dispatches.
  void sendRaw(const Bytes& b, const char* channel = channel::kWorkerHeartbeat) {
    ASSERT_TRUE(raw_->publish(channel, b.data(), b.size()));
    drain();
  }
  /// A heartbeat as `sender_` signs it (not delivered).
  Bytes signedHeartbeat(const std::string& worker_id = "worker-a") {
    Heartbeat m = heartbeat(worker_id);
    EXPECT_TRUE(sender_->publish(channel::kWorkerHeartbeat, m));
    raw_->handleAll();  // to the tap and the receiver
    return wire_.empty() ? Bytes{} : wire_.back().second;
  }

  FakeClock sender_clock_, receiver_clock_;
  std::shared_ptr<MemoryBus> raw_;
  std::vector<std::pair<std::string, Bytes>> wire_;
  std::unique_ptr<Bus> sender_, receiver_;
  std::vector<Subscription> subs_;
  std::vector<std::string> heard_;
  std::vector<int8_t> estops_;
  Subscription tap_;  // last: ends first
};

TEST_F(AuthTest, SignedMessageIsAccepted) {
  Heartbeat m = heartbeat("worker-a");
  ASSERT_TRUE(sender_->publish(channel::kWorkerHeartbeat, m));
  drain();
  ASSERT_EQ(wire_.size(), 1u);
  const Bytes& b = wire_[0].second;
  EXPECT_EQ(b.size(), static_cast<size_t>(m.getEncodedSize()) + kTagBytes);
  EXPECT_EQ(std::string(b.end() - kTagBytes, b.end() - kMacBytes), kTagMagic);
  EXPECT_EQ(heard_, std::vector<std::string>{"worker-a"});
  EXPECT_EQ(counts().accepted, 1);
  EXPECT_EQ(counts().bad(), 0);
}

TEST_F(AuthTest, WrongKeyIsUnauthenticated) {
  Bus forger(raw_, "worker-phantom", sender_clock_, authWith(2));
  Heartbeat m = heartbeat("worker-phantom");
  ASSERT_TRUE(forger.publish(channel::kWorkerHeartbeat, m));
  drain();
  EXPECT_TRUE(heard_.empty());
  EXPECT_EQ(counts().unauthenticated, 1);
  EXPECT_EQ(counts().bad(), 1);
  EXPECT_NE(receiver_->countsSummary().find("1 unauthenticated"), std::string::npos) << receiver_->countsSummary();
}

TEST_F(AuthTest, EveryFlippedBitIsUnauthenticated) {
  const Bytes good = signedHeartbeat();
  ASSERT_EQ(heard_.size(), 1u);
  // One bit in every byte: payload (fingerprint, header, fields), magic and MAC.
  for (size_t i = 0; i < good.size(); ++i) {
    Bytes b = good;
    b[i] ^= static_cast<uint8_t>(1u << (i % 8));
    sendRaw(b);
  }
  EXPECT_EQ(heard_.size(), 1u);
  EXPECT_EQ(counts().unauthenticated, static_cast<long long>(good.size()));
}

TEST_F(AuthTest, TruncatedAndUnsignedAreUnauthenticated) {
  const Bytes good = signedHeartbeat();
  for (size_t cut : {size_t{1}, kMacBytes, kTagBytes, good.size() - 1}) sendRaw(Bytes(good.begin(), good.end() - cut));
  // The same datagram on another channel: the channel is covered by the code.
  Subscription other = receiver_->subscribe<Heartbeat>("GRTC_OTHER", [this](const Heartbeat& h) {
    heard_.push_back(h.worker_id);
  });
  sendRaw(good, "GRTC_OTHER");
  EXPECT_EQ(counts("GRTC_OTHER").unauthenticated, 1);
  // A well-formed, valid, fresh heartbeat without a tag: accepted by a bus without the key only.
  Heartbeat m = heartbeat("worker-phantom");
  m.header = {"worker-phantom", 1, receiver_clock_.wallUtime()};
  sendRaw(encode(m));
  EXPECT_EQ(heard_.size(), 1u);
  EXPECT_EQ(counts().unauthenticated, 5);
  restartReceiver(BusAuth{});
  sendRaw(encode(m));
  EXPECT_EQ(heard_.back(), "worker-phantom");
}

TEST_F(AuthTest, ReplayIsDuplicateThenBeforeTheStartOrOutsideTheWindowUnauthenticated) {
  const Bytes good = signedHeartbeat();
  ASSERT_EQ(heard_.size(), 1u);
  sendRaw(good);  // the same datagram again: the receiver remembers it
  EXPECT_EQ(counts().duplicate, 1);
  // The receiver restarts soon after (within before_start, 5 s): its
  // de-duplication is gone and the capture is recent: heard once more.
  receiver_clock_.advanceSeconds(4);
  restartReceiver();
  sendRaw(good);
  EXPECT_EQ(heard_.size(), 2u) << "within 5 s of the capture a restarted node hears it once more";
  // Restarted later, still within the 30 s window: published before this
  // node started, so a capture.
  receiver_clock_.advanceSeconds(25);
  restartReceiver();
  {
    LogCapture log;
    sendRaw(good);
    EXPECT_EQ(heard_.size(), 2u);
    EXPECT_EQ(counts().unauthenticated, 1);
    EXPECT_NE(log.text().find("published 29.0 s before this process started"), std::string::npos) << log.text();
  }
  // Past the window, the window refuses it too (here alone).
  receiver_clock_.advanceSeconds(2);
  BusAuth forgetful = authWith(1);
  forgetful.before_start = std::chrono::seconds(60);  // only the window is left to refuse it
  restartReceiver(forgetful);
  LogCapture log;
  sendRaw(good);
  EXPECT_EQ(heard_.size(), 2u);
  EXPECT_EQ(counts().unauthenticated, 1);
  EXPECT_NE(log.text().find("outside the 30 s window"), std::string::npos) << log.text();
  EXPECT_NE(log.text().find("unauthenticated"), std::string::npos) << log.text();
}

// A restarted node hears what was published after it started, also from a
// sender whose clock is a little behind (up to before_start).
TEST_F(AuthTest, FreshMessagesAfterARestartAreHeardFromASlowClockToo) {
  receiver_clock_.advanceSeconds(100);
  sender_clock_.advanceSeconds(97);  // 3 s behind the receiver
  restartReceiver();
  signedHeartbeat();
  EXPECT_EQ(heard_.size(), 1u);
  EXPECT_EQ(counts().unauthenticated, 0);
}

TEST_F(AuthTest, WindowHoldsBothWaysAndIsConfigurable) {
  sender_clock_.advanceSeconds(31);  // the sender's clock runs ahead
  signedHeartbeat();
  EXPECT_TRUE(heard_.empty());
  EXPECT_EQ(counts().unauthenticated, 1);
  BusAuth wide = authWith(1);
  wide.window = std::chrono::seconds(60);
  restartReceiver(wide);
  signedHeartbeat();
  EXPECT_EQ(heard_.size(), 1u);
}

TEST_F(AuthTest, UnsignedEngageIsObeyedUnsignedResetIsNot) {
  Estop engage{}, reset{};
  engage.command = Estop::COMMAND_ENGAGE;
  reset.command = Estop::COMMAND_RESET;
  // Unsigned, from the sender id a real e-stop will use, with a huge seq and a time far ahead.
  engage.header = {"estop-x", 1000000, receiver_clock_.wallUtime() + 3600LL * 1000000};
  reset.header = {"estop-x", 1000001, receiver_clock_.wallUtime()};
  sendRaw(encode(engage), channel::kEstop);
  sendRaw(encode(engage), channel::kEstop);  // obeyed again: an unsigned ENGAGE is not de-duplicated
  sendRaw(encode(reset), channel::kEstop);
  EXPECT_EQ(estops_, (std::vector<int8_t>{Estop::COMMAND_ENGAGE, Estop::COMMAND_ENGAGE}));
  EXPECT_EQ(counts(channel::kEstop).unauthenticated, 1);
  // A signed RESET and ENGAGE from the very sender id the forgery used are obeyed: the
  // forgery did not poison de-duplication.
  Bus estop(raw_, "estop-x", sender_clock_, authWith(1));
  Estop r{};
  r.command = Estop::COMMAND_RESET;
  ASSERT_TRUE(estop.publish(channel::kEstop, r));
  Estop e{};
  e.command = Estop::COMMAND_ENGAGE;
  ASSERT_TRUE(estop.publish(channel::kEstop, e));
  drain();
  EXPECT_EQ(estops_, (std::vector<int8_t>{Estop::COMMAND_ENGAGE, Estop::COMMAND_ENGAGE, Estop::COMMAND_RESET,
                                           Estop::COMMAND_ENGAGE}));
}

TEST_F(AuthTest, EngageOnlyOnTheEstopChannel) {
  Estop engage{};
  engage.command = Estop::COMMAND_ENGAGE;
  engage.header = {"estop-x", 1, receiver_clock_.wallUtime()};
  std::vector<int8_t> elsewhere;
  Subscription s = receiver_->subscribe<Estop>("GRTC_OTHER", [&](const Estop& m) { elsewhere.push_back(m.command); });
  sendRaw(encode(engage), "GRTC_OTHER");
  EXPECT_TRUE(elsewhere.empty());
  EXPECT_EQ(counts("GRTC_OTHER").unauthenticated, 1);
}

TEST_F(AuthTest, BusWithoutKeyAcceptsSignedMessages) {
  restartReceiver(BusAuth{});
  signedHeartbeat();
  EXPECT_EQ(heard_, std::vector<std::string>{"worker-a"});
  // A tag is allowed after the encoding; anything else trailing is still malformed.
  Heartbeat m = heartbeat("worker-b");
  m.header = {"worker-b", 1, receiver_clock_.wallUtime()};
  Bytes b = encode(m);
  b.insert(b.end(), kTagBytes, 0);
  sendRaw(b);
  EXPECT_EQ(counts().malformed, 1);
}

// ---- key files ----

class KeyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("grtc-auth-test-" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text, fs::perms mode = fs::perms::owner_read |
                                                                                           fs::perms::owner_write) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    fs::permissions(p, mode);
    return p.string();
  }
  /// The InputError message of fromFile(path) ("" if none).
  static std::string errorOf(const std::string& path) {
    try {
      LabKey::fromFile(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(KeyFileTest, GoodFilesRead) {
  const std::string hex = std::string(kHex);
  const std::string upper = [&] {
    std::string u = hex;
    for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return u;
  }();
  const LabKey a = LabKey::fromFile(write("a.key", hex + "\n"));
  const LabKey b = LabKey::fromFile(write("b.key", upper));  // no newline, upper case
  const LabKey c = LabKey::fromFile(write("c.key", hex + "\r\n", fs::perms::owner_read));  // 0400 is stricter
  const Bytes data{1, 2, 3};
  EXPECT_EQ(a.mac("C", data.data(), data.size()), b.mac("C", data.data(), data.size()));
  EXPECT_EQ(a.mac("C", data.data(), data.size()), c.mac("C", data.data(), data.size()));
  EXPECT_NE(a.mac("C", data.data(), data.size()), a.mac("D", data.data(), data.size()));
}

TEST_F(KeyFileTest, BadFilesAreInputErrorsNamingTheFileWithoutTheKey) {
  const std::string hex = kHex;
  struct Case {
    std::string path, expect;
  };
  const std::vector<Case> cases = {
      {(dir_ / "missing.key").string(), "cannot open"},
      {write("badhex.key", hex.substr(0, 20) + "zz" + hex.substr(22) + "\n"), "character 21 is not a hex digit"},
      {write("short.key", hex.substr(0, 62) + "\n"), "62 hex digits, expected 64"},
      {write("long.key", hex + "ab\n"), "66 hex digits, expected 64"},
      {write("twolines.key", hex.substr(0, 32) + "\n" + hex.substr(32) + "\n"), "more than one line"},
      {write("huge.key", hex + hex + hex), "longer than one line"},
      {write("empty.key", ""), "0 hex digits"},
      {write("open.key", hex + "\n", fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                                         fs::perms::others_read),
       "mode 0644, must be 0600 or stricter"},
      {write("group.key", hex + "\n", fs::perms::owner_read | fs::perms::group_read), "mode 0440"},
      {dir_.string(), "not a regular file"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.path);
    const std::string e = errorOf(c.path);
    EXPECT_NE(e.find(c.path), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << e;
    for (size_t i = 0; i + 8 <= hex.size(); i += 4) EXPECT_EQ(e.find(hex.substr(i, 8)), std::string::npos) << e;
  }
}

TEST_F(KeyFileTest, KeyNeverInLogsOrErrors) {
  LogCapture log;
  const std::string path = write("lab.key", std::string(kHex) + "\n");
  setenv("GRTC_KEY_FILE", path.c_str(), 1);
  const BusAuth auth = labAuth("");
  unsetenv("GRTC_KEY_FILE");
  ASSERT_TRUE(auth.key);
  // A whole exchange with drops of every kind.
  FakeClock clock;
  auto raw = std::make_shared<MemoryBus>();
  Bus a(raw, "a", clock, auth), b(raw, "b", clock, auth), c(raw, "c", clock, authWith(9));
  int heard = 0;
  Subscription s = b.subscribe<Heartbeat>(channel::kWorkerHeartbeat, [&](const Heartbeat&) { ++heard; });
  Heartbeat m = heartbeat("a");
  ASSERT_TRUE(a.publish(channel::kWorkerHeartbeat, m));
  ASSERT_TRUE(c.publish(channel::kWorkerHeartbeat, m));
  const Bytes junk{1, 2, 3};
  ASSERT_TRUE(a.publishRaw(channel::kWorkerHeartbeat, junk.data(), junk.size()));
  raw->handleAll();
  spdlog::info("{}", b.countsSummary());
  EXPECT_EQ(heard, 1);
  std::string errors = log.text();
  // An error message naming the file.
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  try {
    labAuth(path);
    ADD_FAILURE() << "mode 0640 accepted";
  } catch (const InputError& e) {
    errors += e.what();
  }
  EXPECT_NE(errors.find("lab key " + path), std::string::npos) << errors;
  EXPECT_NE(errors.find("unauthenticated"), std::string::npos) << errors;
  const std::string hex = kHex, upper_hex = [&] {
    std::string u = hex;
    for (char& ch : u) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    return u;
  }();
  for (size_t i = 0; i + 8 <= hex.size(); i += 2) {
    EXPECT_EQ(errors.find(hex.substr(i, 8)), std::string::npos) << errors;
    EXPECT_EQ(errors.find(upper_hex.substr(i, 8)), std::string::npos) << errors;
  }
}

TEST_F(KeyFileTest, NoKeyWarnsOnceWhenTheBusIsFirstUsed) {
  LogCapture log;
  unsetenv("GRTC_KEY_FILE");
  const BusAuth auth = labAuth("");
  EXPECT_FALSE(auth.key);
  EXPECT_EQ(log.text(), "") << "nothing before the main has checked its flags";
  FakeClock clock;
  Bus bus(std::make_shared<MemoryBus>(), "a", clock, auth);
  Heartbeat m = heartbeat("a");
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(bus.publish(channel::kWorkerHeartbeat, m));
    bus.handle(0);
  }
  EXPECT_NE(log.text().find("no lab key: messages are not authenticated (--key FILE or GRTC_KEY_FILE)"),
            std::string::npos)
      << log.text();
  std::istringstream lines(log.text());
  int n = 0;
  for (std::string line; std::getline(lines, line);) ++n;
  EXPECT_EQ(n, 1);
}

TEST_F(KeyFileTest, GeneratedKeysAreWrittenWithMode0600AndNotOverwritten) {
  const std::string path = (dir_ / "new.key").string();
  const LabKey k = LabKey::generate();
  k.writeFile(path);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  EXPECT_EQ(fs::file_size(path), 65u);
  const LabKey back = LabKey::fromFile(path);
  const Bytes data{4, 5};
  EXPECT_EQ(k.mac("X", data.data(), data.size()), back.mac("X", data.data(), data.size()));
  const LabKey other = LabKey::generate();
  EXPECT_NE(k.mac("X", data.data(), data.size()), other.mac("X", data.data(), data.size()));
  EXPECT_THROW(other.writeFile(path), InputError);
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write | fs::perms::others_read);
  other.writeFile(path, /*overwrite=*/true);
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  EXPECT_EQ(LabKey::fromFile(path).mac("X", data.data(), data.size()), other.mac("X", data.data(), data.size()));
}

// ---- grtc-bus-fuzz --mutate ----

TEST_F(AuthTest, MutatedCopiesAreUnauthenticatedAndNotMutatedTwice) {
  fuzz::Mutator unsigned_copies(7), wrong_key(8, authWith(3).key);
  const Bytes good = signedHeartbeat();
  for (fuzz::Mutator* m : {&unsigned_copies, &wrong_key}) {
    for (int i = 0; i < 50; ++i) {
      const auto copy = m->copyOf(channel::kWorkerHeartbeat, good.data(), good.size());
      ASSERT_TRUE(copy);
      EXPECT_NE(*copy, good);
      EXPECT_FALSE(m->copyOf(channel::kWorkerHeartbeat, copy->data(), copy->size())) << "a copy heard back";
      sendRaw(*copy);
    }
  }
  EXPECT_EQ(heard_.size(), 1u);
  EXPECT_EQ(counts().unauthenticated, 100);
  // The same copies on a bus without the key: many are valid, fresh messages (what the key stops).
  restartReceiver(BusAuth{});
  fuzz::Mutator again(7);
  for (int i = 0; i < 50; ++i) sendRaw(*again.copyOf(channel::kWorkerHeartbeat, good.data(), good.size()));
  EXPECT_GT(counts().accepted, 0) << receiver_->countsSummary();
}

}  // namespace
}  // namespace grtc::msg
