#include "grtc/messaging/node_loop.h"

#include <algorithm>
#include <thread>

namespace grtc::msg {

void runNode(Bus& bus, Node& node, const std::atomic<bool>& stop, NodeLoopOptions options) {
  Clock::duration wait = Clock::duration::zero();
  bool asked = false;
  while (!node.finished()) {
    if (!bus.dispatch(std::clamp<Clock::duration>(wait, Clock::duration::zero(), options.max_wait)))
      std::this_thread::sleep_for(std::chrono::milliseconds(10));  // a broken socket must not spin a core
    wait = node.step();
    if (stop.load() && !asked) {
      asked = true;
      node.requestStop();
    }
  }
  const Clock& clock = bus.clock();
  const Clock::time_point until = clock.now() + options.linger;
  while (clock.now() < until) {
    bus.dispatch(std::min<Clock::duration>(options.max_wait, until - clock.now()));
    node.step();
  }
}

}  // namespace grtc::msg
