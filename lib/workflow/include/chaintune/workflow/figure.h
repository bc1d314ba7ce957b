#pragma once
// Figures as data: what a figure shows (panels of series, their numbers, titles, scales and
// styles), never how a plotting program is told to draw it. A FigureRenderer turns them into
// PNG files: gnuplot when it is installed, or none. The workflows build figures; the renderer
// comes from the caller (Hooks::figures), so a program or a test can draw nothing.

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "chaintune/io/outputs.h"

namespace chaintune::workflow {

struct Series {
  enum class Style { kLines, kSteps, kPoints, kLinesPoints, kBoxes };
  enum class Mark { kDot, kCircle, kCross, kTriangle };  // of points
  enum class Fill { kSolid, kHatched, kPale };          // of boxes
  std::string title;          // its key entry; empty = none
  std::vector<double> x, y;   // a y that is not finite is no point
  Style style = Style::kLines;
  std::string colour;         // "#rrggbb"; empty = the renderer's next colour
  double width = 1.0;         // line width, or the size of a mark
  bool dashed = false;
  Mark mark = Mark::kDot;
  Fill fill = Fill::kSolid;
};

// A line across the whole panel at x (vertical) or y (horizontal), with an optional label.
struct Rule {
  bool vertical = false;
  double at = 0.0;
  std::string colour, label;
  bool dotted = false;
};

struct Panel {
  std::string title;           // plain text
  std::string xlabel;          // plain text
  std::string ylabel;          // may hold sub- and superscripts: |z|_{∞}
  bool log_x = false, log_y = false;
  bool powers = false;  // a log y axis labelled as powers of ten (10^-4), not as numbers
  std::optional<std::pair<double, double>> x_range, y_range;
  std::vector<Series> series;
  std::vector<Rule> rules;
  std::vector<std::pair<double, std::string>> x_labels;  // named tics instead of numbers
  double box_width = 0.0;                                // of kBoxes series (0: automatic)
  enum class Key { kInside, kOutsideRight, kOutsideTop, kNone };
  Key key = Key::kInside;
  bool narrow = false;  // one of many small panels: its x labels slanted, smaller, 3 digits
  std::string empty = "no data";  // what the panel says when no series has a point

  // A point is drawn when x and y are finite (and positive on a log axis).
  [[nodiscard]] bool drawable(double x, double y) const;
  [[nodiscard]] bool has_points() const;
};

struct Figure {
  std::string file;  // "settling_ecdf.png", in the output folder
  int width = 1000, height = 600, font = 10;
  std::string title;  // over all panels
  int rows = 1, cols = 1;
  std::vector<Panel> panels;
};

class FigureRenderer {
 public:
  virtual ~FigureRenderer() = default;
  // Its name in messages ("gnuplot failed"), and why nothing can be drawn ("gnuplot is not
  // installed"), or empty when figures can be.
  [[nodiscard]] virtual std::string name() const = 0;
  [[nodiscard]] virtual std::string unavailable() const = 0;
  // Draws every figure into out's staging folder; false if any failed (none are then kept).
  virtual bool render(io::OutputSet& out, const std::vector<Figure>& figures) const = 0;
};

// gnuplot, started without a shell, when it is on the PATH.
[[nodiscard]] const FigureRenderer& gnuplot_renderer();
// Draws nothing: "figures are off".
[[nodiscard]] const FigureRenderer& no_renderer();

// The figures drawn and added to `out` by `renderer` (null: gnuplot), and their names; or none,
// with why in `why_not` ("gnuplot is not installed", "nothing to draw").
std::vector<std::string> draw_figures(const FigureRenderer* renderer, io::OutputSet& out,
                                      const std::vector<Figure>& figures, std::string* why_not = nullptr);

// A gnuplot single-quoted string (a path or a title): nothing in it is substituted or run.
[[nodiscard]] std::string gp_string(const std::string& s);

}  // namespace chaintune::workflow
