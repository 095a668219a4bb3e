// The console's screen as text: a top-down map of the shelf to scale and a
// status area, as a pure function of the model and the terminal size (tests
// read it without a terminal; the TUI copies it to ncurses).
//
// Orientation: world x (forward, into the shelf) runs left -> right, y runs
// bottom -> top, as in grtc-scene's pictures. A character cell is taken to be
// twice as tall as wide, so a metre spans twice as many columns as rows.
//
// Glyphs: '#' the shelf walls (a frame around the interior), each object its
// id number (obj_7 -> "7"), the goal "G<n>", '@' the gripper reference point,
// '=' its fingers, '-' the arm towards the base (and the base outline when it
// is in view), '+' the target cursor, 'o' the target disc while choosing, 'S'
// the shown suggestion's target (and its object marked), '.' where an object
// the last action moved used to be ('g' for the goal, highlighted). Labels
// that would overlap move to the nearest free cell.
#pragma once

#include <string>
#include <vector>

#include "grtc/console/console_model.h"

namespace grtc::console {

/// kAlert: what must not be overlooked (the robot line when its e-stop is latched or the bridge is silent).
/// kDim: where objects the last action moved used to be.
enum class CellAttr : unsigned char { kNone, kWall, kObject, kGoal, kSelected, kCursor, kDisc, kGripper, kSuggestion, kStatus, kAlert, kDim };

struct Screen {
  std::vector<std::string> lines;               ///< exactly rows lines of exactly cols characters
  std::vector<std::vector<CellAttr>> attrs;     ///< same shape
};

/// Where the map sits on the screen and its scale.
struct MapGeometry {
  int left = 0, top = 0, cols = 0, rows = 0;  ///< the map's cells on the screen
  double x_min = 0, y_max = 0;                ///< world point at the top-left cell's corner
  double m_per_col = 0.01, m_per_row = 0.02;
  bool valid() const { return cols > 0 && rows > 0; }
  /// Cell of a world point (may be outside the map).
  void toCell(double x, double y, int& col, int& row) const;
  /// World point at the centre of a screen cell.
  void toWorld(int col, int row, double& x, double& y) const;
};

/// Lines at the bottom for the status (session, phase, workers, robot, what
/// the last action changed, message, input).
inline constexpr int kStatusRows = 7;

MapGeometry mapGeometry(const ConsoleModel& model, int cols, int rows);
Screen renderScreen(const ConsoleModel& model, int cols, int rows);

}  // namespace grtc::console
