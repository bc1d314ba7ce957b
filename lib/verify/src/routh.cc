#include "chaintune/verify/routh.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chaintune::verify {

std::vector<double> linear_limit_polynomial(const std::vector<double>& l) {
  const std::size_t n = l.size();
  std::vector<double> c(n);
  double prod = 1.0;
  for (std::size_t i = n; i-- > 0;) {
    prod *= l[i];
    c[i] = prod;
  }
  std::vector<double> poly = {1.0};
  for (std::size_t i = n; i-- > 0;) poly.push_back(c[i]);  // s^{n-1} coefficient is c_n
  return poly;
}

RouthResult routh_hurwitz(const std::vector<double>& a) {
  if (a.empty() || !(a[0] > 0.0)) throw std::invalid_argument("routh_hurwitz: leading coefficient must be > 0");
  const std::size_t n = a.size() - 1;  // degree
  RouthResult r;
  // Rows of the Routh array: row 0 = a0, a2, a4...; row 1 = a1, a3, ...
  const std::size_t width = n / 2 + 1;
  std::vector<std::vector<double>> rows(n + 1, std::vector<double>(width + 1, 0.0));
  for (std::size_t i = 0; i <= n; ++i) rows[i % 2 == 0 ? 0 : 1][i / 2] = a[i];
  r.hurwitz = true;
  for (std::size_t i = 2; i <= n; ++i) {
    const double pivot = rows[i - 1][0];
    if (pivot == 0.0) {
      r.hurwitz = false;
      break;
    }
    for (std::size_t j = 0; j < width; ++j)
      rows[i][j] = (pivot * rows[i - 2][j + 1] - rows[i - 2][0] * rows[i - 1][j + 1]) / pivot;
  }
  for (std::size_t i = 0; i <= n; ++i) {
    r.first_column.push_back(rows[i][0]);
    if (!(rows[i][0] > 0.0)) r.hurwitz = false;
  }
  // Roots from the companion matrix.
  if (n > 0) {
    Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    for (std::size_t j = 0; j < n; ++j) comp(0, static_cast<Eigen::Index>(j)) = -a[j + 1] / a[0];
    for (std::size_t i = 1; i < n; ++i) comp(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i - 1)) = 1.0;
    const Eigen::VectorXcd roots = comp.eigenvalues();
    r.max_real_root = roots.real().maxCoeff();
  }
  return r;
}

}  // namespace chaintune::verify
