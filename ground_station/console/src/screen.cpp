#include "screen.hpp"

#include <curses.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "edgeflight/console/render.hpp"

namespace edgeflight::console {

namespace {

enum Pair : short { kPairGood = 1, kPairWarn, kPairBad, kPairTitle };

int attr_of(Style s, bool colors) {
  switch (s) {
    case Style::kTitle: return A_BOLD;
    case Style::kDim: return A_DIM;
    case Style::kGood: return colors ? COLOR_PAIR(kPairGood) | A_BOLD : A_BOLD;
    case Style::kWarn: return colors ? COLOR_PAIR(kPairWarn) | A_BOLD : A_BOLD;
    case Style::kBad: return colors ? COLOR_PAIR(kPairBad) | A_BOLD : A_REVERSE;
    case Style::kNormal: break;
  }
  return A_NORMAL;
}

void put(int row, int col, const std::string& text, int attr = A_NORMAL) {
  const int width = COLS - col;
  if (row < 0 || row >= LINES || width <= 0) return;
  attron(attr);
  mvaddnstr(row, col, text.c_str(), width);
  attroff(attr);
}

}  // namespace

Screen::Screen() {
  // initscr() would exit the process on a bad terminal; say what to do instead.
  if (isatty(STDIN_FILENO) == 0 || isatty(STDOUT_FILENO) == 0) {
    throw std::runtime_error("the console needs a terminal on stdin and stdout (use --headless otherwise)");
  }
  const char* term = std::getenv("TERM");
  screen_ = newterm(nullptr, stdout, stdin);
  if (screen_ == nullptr) {
    throw std::runtime_error(std::string("cannot use terminal type '") + (term != nullptr ? term : "") +
                             "' (set TERM, or use --headless)");
  }
  set_term(screen_);
  cbreak();
  noecho();
  keypad(stdscr, TRUE);
  nodelay(stdscr, TRUE);  // getch() never blocks the executor
  set_escdelay(25);
  curs_set(0);
  if (has_colors()) {
    start_color();
    use_default_colors();
    init_pair(kPairGood, COLOR_GREEN, -1);
    init_pair(kPairWarn, COLOR_YELLOW, -1);
    init_pair(kPairBad, COLOR_RED, -1);
    init_pair(kPairTitle, COLOR_CYAN, -1);
    colors_ = true;
  }
}

Screen::~Screen() {
  endwin();
  delscreen(screen_);
}

std::vector<int> Screen::read_keys() {
  std::vector<int> keys;
  for (int ch = getch(); ch != ERR; ch = getch()) {
    switch (ch) {
      case KEY_UP: keys.push_back(key::kUp); break;
      case KEY_DOWN: keys.push_back(key::kDown); break;
      case KEY_LEFT: keys.push_back(key::kLeft); break;
      case KEY_RIGHT: keys.push_back(key::kRight); break;
      case KEY_BTAB: keys.push_back(key::kBackTab); break;
      case KEY_ENTER:
      case '\r': keys.push_back(key::kEnter); break;
      case KEY_RESIZE: break;  // the next draw uses the new size
      default:
        if (ch >= 0 && ch < 0x100) keys.push_back(ch);
        break;
    }
  }
  return keys;
}

void Screen::draw(const Console& console, std::uint64_t now_ns, const std::string& header, const std::string& log) {
  erase();
  int row = 0;
  put(row++, 0, std::string(static_cast<std::size_t>(COLS), ' '), A_REVERSE);
  put(0, 0, " EdgeFlight ground station  " + header, A_REVERSE | A_BOLD);
  put(row++, 0, "vehicles:" + render_tabs(console, now_ns));

  const VehicleState* v = console.fleet().find(console.selected());
  const int bottom = LINES - 3;  // three status lines at the bottom
  if (v != nullptr) {
    for (const StyledLine& l : render_panel(console, *v, now_ns, COLS)) {
      if (row >= bottom) break;
      put(row++, 0, l.text, attr_of(l.style, colors_));
    }
    // Two plots side by side when there is room, else the sideways one (the paper's main axis).
    int plot_rows = std::min(21, bottom - row - 2);
    if (plot_rows % 2 == 0) --plot_rows;  // odd: the zero line sits in the middle
    if (plot_rows >= 3) {
      const bool both = COLS >= 2 * (7 + 24) + 2;
      const int width = both ? (COLS - 2) / 2 - 7 : COLS - 7;
      char span[48];
      std::snprintf(span, sizeof span, "  (last %.0f s)", width * console.fleet().config().history_period_s);
      put(row, 0, std::string("vy right [m/s]") + span + "  *est o truth =ref", A_BOLD);
      if (both) put(row, (COLS - 2) / 2 + 2, std::string("vx forward [m/s]") + span, A_BOLD);
      ++row;
      const auto vy = render_plot(v->history, 1, width, plot_rows);
      const auto vx = both ? render_plot(v->history, 0, width, plot_rows) : std::vector<std::string>{};
      for (int r = 0; r < plot_rows && row < bottom; ++r, ++row) {
        put(row, 0, vy[static_cast<std::size_t>(r)]);
        if (both) put(row, (COLS - 2) / 2 + 2, vx[static_cast<std::size_t>(r)]);
      }
    }
  }
  if (console.help_visible()) {
    const auto help = render_help();
    const int top = 2;
    for (int i = 0; i < static_cast<int>(help.size()) && top + i < bottom; ++i) {
      put(top + i, 0, std::string(static_cast<std::size_t>(COLS), ' '), A_REVERSE);
      put(top + i, 1, help[static_cast<std::size_t>(i)], A_REVERSE);
    }
  }
  const std::string confirm = console.pending_confirmation(now_ns);
  if (!confirm.empty()) {
    put(LINES - 3, 0, ">>> " + confirm + " <<<", attr_of(Style::kBad, colors_) | A_BOLD);
  } else if (!console.recent_events().empty()) {
    put(LINES - 3, 0, console.recent_events().back());
  }
  if (!log.empty()) put(LINES - 2, 0, "log: " + log, A_DIM);
  put(LINES - 1, 0,
      "arrows ref +-0.1  SPACE stop  a arm  d disarm  e engage  h hover  l land  TAB next  ? help  q quit",
      A_REVERSE);
  refresh();
}

}  // namespace edgeflight::console
