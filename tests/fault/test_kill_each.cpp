// Kill each service of a running pipeline in turn: event_driver (the real recording, looped),
// rgb_capture (the video at 25 fps), event_frames (plain and aligned at the RGB stamps),
// calibration, motion, detector (the shipped rgb model), blend, fusion, recorder and the
// health_monitor itself, each a separate process over DDS. For each one: SIGKILL; the health
// monitor reports it stale within its stale_after_s; every other process keeps running; the same
// command started again (as systemd's Restart= does, with no clean-up between) is reported back.
// A reader of the killed writer may exit 75 (a data-sharing reader lost, Fast DDS 2.9.1, see
// evfuse/dds/datasharing_failure.hpp): the test restarts it as systemd would and requires it back.
#include <signal.h>

#include "evfuse/dds/datasharing_failure.hpp"

#include "pipeline_setup.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

/// @brief Polls the monitor's stderr until `seen(err)` is true or `timeout` passes.
template <class Pred>
bool poll_monitor(Subprocess& monitor, std::chrono::seconds timeout, Pred seen) {
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    if (seen(monitor.err())) return true;
    std::this_thread::sleep_for(milliseconds(100));
  }
  return false;
}

/// @brief Waits until `text` appears in the monitor's stderr after `from` (a byte offset).
bool monitor_says(Subprocess& monitor, const std::string& text, std::size_t from,
                  std::chrono::seconds timeout) {
  return poll_monitor(monitor, timeout, [&](const std::string& err) {
    return err.size() > from && err.find(text, from) != std::string::npos;
  });
}

/// @brief The Fast DDS 2.9.1 assertion a participant can hit while it is deleted, when a remote
/// participant's lease check races its removal (seen once in CI, on SIGTERM after the kills).
bool fastdds_lease_assertion(const std::string& err) {
  return err.find("check_remote_participant_liveliness") != std::string::npos &&
         err.find("GUID_t::unknown() != remote_participant->m_guid") != std::string::npos;
}

/// @brief Waits until a periodic report line after `from` shows `name` in a state other than
/// STALE (the monitor prints "<name> <state> ..." every report_period_s).
bool monitor_reports_live(Subprocess& monitor, const std::string& name, std::size_t from,
                          std::chrono::seconds timeout) {
  return poll_monitor(monitor, timeout, [&](const std::string& err) {
    for (std::size_t at = err.find(name + " ", from); at != std::string::npos;
         at = err.find(name + " ", at + 1)) {
      const std::size_t state = err.find_first_not_of(' ', at + name.size());
      if (state != std::string::npos && err.compare(state, 5, "STALE") != 0 &&
          err.compare(state, 2, "is") != 0) {
        return true;
      }
    }
    return false;
  });
}

struct Running {
  Service service;
  Subprocess process;
};

TEST(KillEach, EveryKilledServiceIsReportedAndRejoinsAfterARestart) {
  if (!std::filesystem::exists(kFaultRecording)) GTEST_SKIP() << "missing: " << kFaultRecording;
  if (!std::filesystem::exists(kFaultVideo)) GTEST_SKIP() << kFaultVideo << " missing: opencv-doc";
  MatrixSetup m;
  Service mon = m.health_monitor();
  {
    std::string t = read_text(mon.config);
    t = replace_once(t, "stale_after_s: 3.0", "stale_after_s: 1.5");
    t = replace_once(t, "report_period_s: 5.0", "report_period_s: 0.5");
    std::ofstream(mon.config) << t;
  }
  auto monitor = start({mon.binary, "--config", mon.config.string()});
  std::vector<Running> all;
  for (auto make : {&MatrixSetup::event_driver, &MatrixSetup::rgb_capture_25fps,
                    &MatrixSetup::event_frames, &MatrixSetup::event_frames_at_rgb,
                    &MatrixSetup::calibration, &MatrixSetup::motion, &MatrixSetup::detector,
                    &MatrixSetup::blend, &MatrixSetup::fusion, &MatrixSetup::recorder}) {
    Service s = (m.*make)();
    auto p = start({s.binary, "--config", s.config.string()});
    all.push_back({std::move(s), std::move(p)});
  }
  for (const auto& r : all) {
    ASSERT_TRUE(monitor_says(monitor, r.service.name, 0, std::chrono::seconds(60)))
        << r.service.name << " never reported\n"
        << monitor.err();
  }
  int restarted_for_datasharing = 0;
  const auto others_alive = [&](std::size_t except, const std::string& when,
                                bool monitor_too = true) {
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (k == except || all[k].process.running()) continue;
      Running& r = all[k];
      if (r.process.wait(milliseconds(0)) != dds::kExitDataSharingLost) {
        ADD_FAILURE() << when << ": " << r.service.name << " died\n" << r.process.err();
        continue;
      }
      std::cout << when << ": " << r.service.name
                << " exited 75 (data-sharing reader lost), restarted as systemd would" << std::endl;
      ++restarted_for_datasharing;
      r.process = start({r.service.binary, "--config", r.service.config.string()});
      // Past the monitor's stale_after_s, a live state can only come from the new process.
      std::this_thread::sleep_for(milliseconds(2000));
      EXPECT_TRUE(monitor_reports_live(monitor, r.service.name, monitor.err().size(),
                                       std::chrono::seconds(30)))
          << when << ": " << r.service.name << " not back after its restart\n"
          << r.process.err();
    }
    if (monitor_too) {
      EXPECT_TRUE(monitor.running()) << when << ": the monitor died\n" << monitor.err();
    }
  };
  for (std::size_t i = 0; i < all.size(); ++i) {
    Running& r = all[i];
    const std::string when = "after killing " + r.service.name;
    std::size_t mark = monitor.err().size();
    const auto t0 = Clock::now();
    r.process.signal(SIGKILL);
    EXPECT_EQ(r.process.wait(milliseconds(5000)), 128 + SIGKILL);
    EXPECT_TRUE(monitor_says(monitor, r.service.name + " is stale", mark, std::chrono::seconds(4)))
        << when << ": not reported stale";
    const double stale_s = std::chrono::duration<double>(Clock::now() - t0).count();
    others_alive(i, when);
    mark = monitor.err().size();
    const auto t1 = Clock::now();
    r.process = start({r.service.binary, "--config", r.service.config.string()});
    EXPECT_TRUE(monitor_says(monitor, r.service.name + " is back", mark, std::chrono::seconds(30)))
        << when << ": not back after the restart\n"
        << r.process.err();
    const double back_s = std::chrono::duration<double>(Clock::now() - t1).count();
    std::cout << r.service.name << ": stale after " << stale_s << " s, back " << back_s
              << " s after the restart" << std::endl;
    others_alive(all.size(), when + " and restarting it");
  }
  // The monitor itself: killed and restarted, it sees every service again.
  monitor.signal(SIGKILL);
  EXPECT_EQ(monitor.wait(milliseconds(5000)), 128 + SIGKILL);
  others_alive(all.size(), "after killing the monitor", false);
  monitor = start({mon.binary, "--config", mon.config.string()});
  for (const auto& r : all) {
    EXPECT_TRUE(monitor_says(monitor, r.service.name, 0, std::chrono::seconds(20)))
        << "the restarted monitor does not see " << r.service.name;
  }
  std::cout << restarted_for_datasharing << " restart(s) after a lost data-sharing reader (exit 75)"
            << std::endl;
  for (auto& r : all) r.process.signal(SIGTERM);
  for (auto& r : all) {
    const auto code = r.process.wait(milliseconds(20000));
    if (code == 128 + SIGABRT && fastdds_lease_assertion(r.process.err())) {
      std::cout << r.service.name << ": Fast DDS 2.9.1 lease-check assertion while stopping "
                << "(PDP::check_remote_participant_liveliness; see the README, Known limitations)"
                << std::endl;
      continue;
    }
    EXPECT_EQ(code, 0) << r.service.name << "\n" << r.process.err();
  }
  monitor.signal(SIGTERM);
  EXPECT_EQ(monitor.wait(milliseconds(10000)), 0);
}

}  // namespace
}  // namespace evfuse::it
