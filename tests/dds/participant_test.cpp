#include "mapless/dds/participant.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "mapless/dds/qos.hpp"
#include "mapless_ddsPubSubTypes.h"

namespace mapless::dds {
namespace {

// A domain of its own for each test process, so parallel runs do not meet.
int test_domain() {
  // Its own domain (from CTest), offset by the process id: the tests of this file run side by side.
  if (const char* d = std::getenv("MAPLESS_TEST_DOMAIN")) return std::atoi(d) + static_cast<int>(::getpid() % 10);
  return 200 + static_cast<int>(::getpid() % 30);
}

// Waits up to 5 s for a sample; true if one was taken.
template <class T>
bool take_within(fdds::DataReader* reader, T& sample) {
  fdds::SampleInfo info;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    if (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK &&
        info.valid_data)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

class ProfileTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ProfileTest, TwoParticipantsExchangeATrajectory) {
  auto profile = resolve_profile(GetParam(), default_profile_dir());
  ASSERT_TRUE(profile.ok()) << profile.status().message();
  Participant a(test_domain(), profile.value(), "test_a");
  Participant b(test_domain(), profile.value(), "test_b");
  auto* wt = a.topic<mapless::msg::TrajectoryPubSubType>(topic_name(TopicKind::kTrajectory));
  auto* rt = b.topic<mapless::msg::TrajectoryPubSubType>(topic_name(TopicKind::kTrajectory));
  auto* writer = a.writer(wt, writer_qos(TopicKind::kPolicy));  // reliable for the test
  auto* reader = b.reader(rt, reader_qos(TopicKind::kPolicy));
  mapless::msg::Trajectory sent;
  sent.env_id(1);
  sent.robot_id(3);
  sent.tick(42);
  sent.values_m() = {0.2f, 0.0f, 0.0f, 0.0f};
  sent.values_m()[3] = -1.4f;
  // Discovery takes a moment: keep writing until the reader has it.
  mapless::msg::Trajectory got;
  bool received = false;
  for (int i = 0; i < 50 && !received; ++i) {
    ASSERT_EQ(writer->write(&sent), true);
    fdds::SampleInfo info;
    for (int k = 0; k < 20 && !received; ++k) {
      received = reader->take_next_sample(&got, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK &&
                 info.valid_data;
      if (!received) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ASSERT_TRUE(received);
  EXPECT_EQ(got.robot_id(), 3);
  EXPECT_EQ(got.tick(), 42u);
  EXPECT_FLOAT_EQ(got.values_m()[3], -1.4f);
}

INSTANTIATE_TEST_SUITE_P(Profiles, ProfileTest, ::testing::Values("udp_loopback", "shm"));

// The transport-loss filter runs on Fast DDS's sending path (its threads, under TSan in CI): with
// p = 0.5 about half of 400 best-effort trajectories arrive, and its counts cover every datagram.
TEST(TransportLoss, DropsAboutHalfAndCountsEveryDatagram) {
  auto profile = resolve_profile("udp_loopback", default_profile_dir());
  ASSERT_TRUE(profile.ok());
  const TransportLoss loss{0.5, 7};
  Participant a(test_domain(), profile.value(), "test_lossy", &loss);
  Participant b(test_domain(), profile.value(), "test_b");
  // A topic of its own: another test process in the same domain must not add readers or samples.
  const std::string topic = "mapless_test/transport_loss";
  auto* writer = a.writer(a.topic<mapless::msg::TrajectoryPubSubType>(topic), writer_qos(TopicKind::kTrajectory));
  auto* reader = b.reader(b.topic<mapless::msg::TrajectoryPubSubType>(topic), reader_qos(TopicKind::kTrajectory));
  // Matched before the count starts.
  for (int i = 0; i < 500; ++i) {
    fdds::PublicationMatchedStatus st;
    writer->get_publication_matched_status(st);
    if (st.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  a.drop_data_of(writer);
  mapless::msg::Trajectory t;
  t.values_m() = {0.0f, 0.0f};
  int got = 0;
  fdds::SampleInfo info;
  for (int i = 0; i < 400; ++i) {
    t.seq(static_cast<std::uint64_t>(i));
    ASSERT_TRUE(writer->write(&t));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    while (reader->take_next_sample(&t, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      got += info.valid_data ? 1 : 0;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  while (reader->take_next_sample(&t, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
    got += info.valid_data ? 1 : 0;
  const auto dropped = a.transport_dropped(), passed = a.transport_passed();
  EXPECT_EQ(dropped + passed, 400u) << "every DATA datagram went through the filter, once (one reader)";
  EXPECT_GT(got, 140);
  EXPECT_LT(got, 260);
  EXPECT_LE(static_cast<std::uint64_t>(got), passed) << "nothing arrived that the filter dropped";
}

TEST(Profile, UnknownChoicesAndMissingFilesAreNamed) {
  EXPECT_NE(resolve_profile("lan", default_profile_dir())
                .status()
                .message()
                .find("expected udp_loopback, shm or FILE.xml:PROFILE"),
            std::string::npos);
  EXPECT_NE(resolve_profile("/nonexistent.xml:p", default_profile_dir()).status().message().find("/nonexistent.xml"),
            std::string::npos);
}

TEST(Check, AFailedReturnCodeNamesWhatFailedAndItsCode) {
  using eprosima::fastrtps::types::ReturnCode_t;
  EXPECT_TRUE(check(ReturnCode_t::RETCODE_OK, "writing a scan").is_ok());
  const Status eager = check(ReturnCode_t::RETCODE_TIMEOUT, "writing a scan");
  EXPECT_FALSE(eager.is_ok());
  EXPECT_NE(eager.message().find("writing a scan failed (Fast DDS return code 10)"), std::string::npos) << eager.message();
  // The lazy form makes its description only when the call failed, and says the same.
  int made = 0;
  auto what = [&made] {
    ++made;
    return std::string("writing a scan");
  };
  EXPECT_TRUE(check(ReturnCode_t::RETCODE_OK, what).is_ok());
  EXPECT_EQ(made, 0);
  const Status lazy = check(ReturnCode_t::RETCODE_TIMEOUT, what);
  EXPECT_EQ(made, 1);
  EXPECT_EQ(lazy.message(), eager.message());
}

TEST(Participant, AMissingParticipantProfileThrowsWithItsName) {
  auto profile = resolve_profile("udp_loopback", default_profile_dir());
  ASSERT_TRUE(profile.ok());
  Profile wrong = profile.value();
  wrong.name = "no_such_profile";
  try {
    Participant p(test_domain(), wrong, "test");
    FAIL() << "expected BuildError";
  } catch (const BuildError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mapless::dds

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  mapless::throw_if_error(mapless::dds::disable_intraprocess_delivery());
  return RUN_ALL_TESTS();
}
