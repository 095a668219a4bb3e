// The report's figure, after the paper's Fig. 5: per scene, the success rate
// (top) and the mean planning time with 95 % CI error bars (bottom), one
// colour per approach. As in the paper, a guided approach's bar is split:
// dark for planning, light for the time spent producing high-level actions.
// Drawn with cairo to SVG (for documents) and PNG (for a quick look).
#pragma once

#include <string>

#include "harness_report.h"

namespace grtc::bench {

/// Writes the figure to both files; throws InputError if one cannot be written.
void writeFigure(const Report& report, const std::string& svg_path, const std::string& png_path);

/// "S4" for "scene_04" or "SET/scene_04" (the paper's names; the figure writes
/// the set under its scenes), the name after the set otherwise.
std::string shortSceneLabel(const std::string& scene);

}  // namespace grtc::bench
