// layoutTimeline (video.h): a session's phases and executions as video segments.
#include <fmt/format.h>

#include <algorithm>

#include "grtc/sim/video.h"

namespace grtc::sim {
namespace {

class Layout {
 public:
  Layout(const Timeline& tl, double max_pause_s, double hold_s) : tl_(tl), max_pause_s_(max_pause_s), hold_s_(hold_s) {}

  std::vector<VideoSegment> run() {
    hold(tl_.first, 0, 0, hold_s_, tl_.start_label);
    double t = 0;
    const Snapshot* shown = &tl_.first;
    for (const TimelineExecution& e : tl_.executions) {
      pause(*shown, t, e.t0_s);
      VideoSegment seg;
      seg.kind = VideoSegment::Kind::kMotion;
      seg.state = e.start, seg.plan = e.plan, seg.t0_s = e.t0_s;
      seg.t1_s = std::max(e.t1_s, e.t0_s);
      seg.label = e.label;
      annotate(seg, e.t0_s);
      out_.push_back(std::move(seg));
      t = std::max(e.t0_s, e.t1_s);
      shown = e.after.empty() ? &e.start : &e.after;
    }
    pause(*shown, t, tl_.end_s);
    hold(tl_.last.empty() ? *shown : tl_.last, tl_.end_s, tl_.end_s, hold_s_, tl_.end_label);
    return std::move(out_);
  }

 private:
  const TimelineMark* markAt(double t) const {
    const TimelineMark* at = nullptr;
    for (const TimelineMark& m : tl_.marks)
      if (m.t_s <= t) at = &m;
    return at;
  }

  void annotate(VideoSegment& seg, double t) {
    const TimelineMark* m = markAt(t);
    const int action = m ? m->action : -1;
    if (m) seg.detail = m->detail, seg.target = m->target;
    seg.clear_trail = action != last_action_;
    last_action_ = action;
  }

  void hold(const Snapshot& state, double t0, double t1, double video_s, std::string label) {
    VideoSegment seg;
    seg.state = state, seg.t0_s = t0, seg.t1_s = t1, seg.video_s = video_s, seg.label = std::move(label);
    annotate(seg, t0);
    out_.push_back(std::move(seg));
  }

  void pause(const Snapshot& state, double a, double b) {
    if (b <= a) return;
    std::vector<double> cuts = {a};
    for (const TimelineMark& m : tl_.marks)
      if (m.t_s > a && m.t_s < b) cuts.push_back(m.t_s);
    cuts.push_back(b);
    const double shown = std::min(b - a, max_pause_s_);
    const bool shortened = b - a > max_pause_s_;
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
      const TimelineMark* m = markAt(cuts[i]);
      const double len = cuts[i + 1] - cuts[i];
      hold(state, cuts[i], cuts[i + 1], shown * len / (b - a),
           fmt::format("{} ({:.1f} s{})", m ? m->phase : "before the session", len, shortened ? ", shortened" : ""));
    }
  }

  const Timeline& tl_;
  double max_pause_s_, hold_s_;
  std::vector<VideoSegment> out_;
  int last_action_ = -2;
};

}  // namespace

std::vector<VideoSegment> layoutTimeline(const Timeline& timeline, double max_pause_s, double hold_s) {
  return Layout(timeline, max_pause_s, hold_s).run();
}

}  // namespace grtc::sim
