// A console model on scenes/bench/scene_02.xml's start state, with a fake
// clock and the actions and cancels it sends recorded.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "grtc/console/console_model.h"
#include "grtc/messaging/convert.h"
#include "grtc/sim/scene.h"
#include "grtc/sim/world.h"

namespace grtc::console::test {

struct ConsoleFixture {
  std::shared_ptr<const sim::Scene> scene =
      sim::Scene::loadFile(std::string(GRTC_SOURCE_DIR) + "/scenes/bench/scene_02.xml");
  std::vector<grtc_msgs::action_t> sent;
  std::vector<std::string> cancels;
  double clock_s = 100.0;
  ConsoleModel model{[this](const grtc_msgs::action_t& a) { sent.push_back(a); },
                     [this](const std::string& s) { cancels.push_back(s); }, ConsoleOptions{},
                     [this] { return clock_s; }};

  ConsoleFixture() {
    model.setScene(scene, "scene02");
    sim::World world(scene);
    model.onWorldState(msg::worldStateOf(world, "scene02", 1, "sim"));
    status("guidance", 0);
  }
  void status(const std::string& state, int action_index, const std::string& session = "s1") {
    grtc_msgs::session_status_t st{};
    st.session_id = session;
    st.state = state;
    st.source = "console";
    st.action_index = action_index;
    model.onSessionStatus(st);
  }
  void keys(const std::string& text) {
    for (char c : text) model.onKey(c == '\n' ? key::kEnter : c);
  }
};

}  // namespace grtc::console::test
