#include "grtc/console/tui.h"

#include <curses.h>
#include <unistd.h>

#include <stdexcept>

#include "grtc/console/map_view.h"

namespace grtc::console {
namespace {

/// initscr ... endwin, also when the loop throws.
class Terminal {
 public:
  Terminal() {
    if (!isatty(STDIN_FILENO) || !isatty(STDOUT_FILENO))
      throw std::runtime_error("the console needs a terminal (use --script FILE or --stdin without one)");
    initscr();
    cbreak();
    noecho();
    keypad(stdscr, TRUE);
    set_escdelay(25);
    curs_set(0);
    timeout(30);
    mousemask(BUTTON1_CLICKED | BUTTON1_PRESSED, nullptr);
    mouseinterval(0);
    if (has_colors()) {
      start_color();
      use_default_colors();
      init_pair(1, COLOR_WHITE, -1);   // walls
      init_pair(2, COLOR_YELLOW, -1);  // objects
      init_pair(3, COLOR_GREEN, -1);   // goal
      init_pair(4, COLOR_BLACK, COLOR_CYAN);  // selected
      init_pair(5, COLOR_MAGENTA, -1);  // cursor, disc
      init_pair(6, COLOR_CYAN, -1);    // gripper
      init_pair(7, COLOR_BLUE, -1);    // suggestion
      init_pair(8, COLOR_WHITE, COLOR_RED);  // alert (e-stop latched, bridge silent)
    }
  }
  ~Terminal() { endwin(); }
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;
};

attr_t cursesAttr(CellAttr a) {
  const bool color = has_colors();
  switch (a) {
    case CellAttr::kWall: return color ? COLOR_PAIR(1) | A_DIM : A_DIM;
    case CellAttr::kObject: return color ? COLOR_PAIR(2) : A_NORMAL;
    case CellAttr::kGoal: return (color ? COLOR_PAIR(3) : A_NORMAL) | A_BOLD;
    case CellAttr::kSelected: return (color ? COLOR_PAIR(4) : A_REVERSE) | A_BOLD;
    case CellAttr::kCursor: return (color ? COLOR_PAIR(5) : A_NORMAL) | A_BOLD;
    case CellAttr::kDisc: return color ? COLOR_PAIR(5) : A_DIM;
    case CellAttr::kGripper: return color ? COLOR_PAIR(6) : A_NORMAL;
    case CellAttr::kSuggestion: return (color ? COLOR_PAIR(7) : A_NORMAL) | A_BOLD;
    case CellAttr::kAlert: return (color ? COLOR_PAIR(8) : A_REVERSE) | A_BOLD;
    case CellAttr::kDim: return A_DIM;
    case CellAttr::kStatus: case CellAttr::kNone: break;
  }
  return A_NORMAL;
}

void draw(const ConsoleModel& model) {
  int rows = 0, cols = 0;
  getmaxyx(stdscr, rows, cols);
  const Screen s = renderScreen(model, cols, rows);
  erase();
  for (int r = 0; r < rows && r < static_cast<int>(s.lines.size()); ++r) {
    for (int c = 0; c < cols && c < static_cast<int>(s.lines[r].size()); ++c) {
      const char ch = s.lines[r][c];
      if (ch == ' ' && s.attrs[r][c] == CellAttr::kNone) continue;
      // The last cell of the screen cannot be written without scrolling.
      if (r == rows - 1 && c == cols - 1) continue;
      mvaddch(r, c, static_cast<chtype>(static_cast<unsigned char>(ch)) | cursesAttr(s.attrs[r][c]));
    }
  }
  refresh();
}

int mapKey(int ch) {
  switch (ch) {
    case KEY_UP: return key::kUp;
    case KEY_DOWN: return key::kDown;
    case KEY_LEFT: return key::kLeft;
    case KEY_RIGHT: return key::kRight;
    case KEY_SR: return key::kShiftUp;
    case KEY_SF: return key::kShiftDown;
    case KEY_SLEFT: return key::kShiftLeft;
    case KEY_SRIGHT: return key::kShiftRight;
    case KEY_ENTER: case '\r': return key::kEnter;
    case KEY_BACKSPACE: case 8: return key::kBackspace;
    default: return ch;
  }
}

void handleKey(ConsoleModel& model, int ch) {
  {
    if (ch == KEY_MOUSE) {
      MEVENT ev;
      if (getmouse(&ev) == OK && (ev.bstate & (BUTTON1_CLICKED | BUTTON1_PRESSED))) {
        int rows = 0, cols = 0;
        getmaxyx(stdscr, rows, cols);
        const MapGeometry g = mapGeometry(model, cols, rows);
        if (g.valid() && ev.y >= g.top && ev.y < g.top + g.rows) {
          double x = 0, y = 0;
          g.toWorld(ev.x, ev.y, x, y);
          model.onClick(x, y, 1.5 * g.m_per_col);
        }
      }
    } else if (ch != ERR && ch != KEY_RESIZE) {
      model.onKey(mapKey(ch));
    }
  }
}

}  // namespace

void runTui(ConsoleModel& model, const std::function<void(int)>& pump, const std::function<bool()>& stop) {
  Terminal term;
  draw(model);
  while (!model.quitRequested() && !stop()) {
    pump(30);
    // Every key typed meanwhile (a pasted command arrives at once), then redraw.
    timeout(30);
    for (int ch = getch(); ch != ERR && !model.quitRequested(); ch = getch()) {
      timeout(0);
      handleKey(model, ch);
    }
    draw(model);  // ncurses sends only what changed; KEY_RESIZE lands here too
  }
}

}  // namespace grtc::console
