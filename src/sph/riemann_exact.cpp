// Exact Riemann solver for the 1D Euler equations of an ideal gas.
// Reference: E. F. Toro, "Riemann Solvers and Numerical Methods for Fluid
// Dynamics", 3rd ed., Springer 2009, chapter 4 (pressure function sec. 4.2-4.3,
// initial guesses and Newton iteration sec. 4.3.2, sampling sec. 4.5).
#include "sph/riemann_exact.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace spmhd {

namespace {

bool PositiveFinite(double x) { return std::isfinite(x) && x > 0.0; }

void CheckState(const PrimState &s, const char *side) {
  if (!PositiveFinite(s.rho))
    throw std::invalid_argument(std::string("ExactRiemann: non-positive density on ") + side);
  if (!PositiveFinite(s.P))
    throw std::invalid_argument(std::string("ExactRiemann: non-positive pressure on ") + side);
  if (!std::isfinite(s.v))
    throw std::invalid_argument(std::string("ExactRiemann: non-finite velocity on ") + side);
}

} // namespace

ExactRiemann::ExactRiemann(const PrimState &left, const PrimState &right, double gamma)
    : L_(left), R_(right), gamma_(gamma), cL_(0.0), cR_(0.0), pstar_(0.0), vstar_(0.0) {
  if (!std::isfinite(gamma) || !(gamma > 1.0))
    throw std::invalid_argument("ExactRiemann: gamma must be > 1");
  CheckState(L_, "left");
  CheckState(R_, "right");

  cL_ = std::sqrt(gamma_ * L_.P / L_.rho);
  cR_ = std::sqrt(gamma_ * R_.P / R_.rho);

  // Pressure positivity condition (Toro eq. 4.40): otherwise vacuum is generated.
  const double dv_crit = 2.0 * (cL_ + cR_) / (gamma_ - 1.0) - (R_.v - L_.v);
  if (!(dv_crit > 0.0))
    throw std::runtime_error("ExactRiemann: initial data generate vacuum");

  pstar_ = SolvePStar();

  double fL, dfL, fR, dfR;
  PressureFunction(pstar_, L_, cL_, fL, dfL);
  PressureFunction(pstar_, R_, cR_, fR, dfR);
  vstar_ = 0.5 * (L_.v + R_.v) + 0.5 * (fR - fL); // Toro eq. 4.9
}

double ExactRiemann::PStar() const { return pstar_; }
double ExactRiemann::VStar() const { return vstar_; }

double ExactRiemann::InternalEnergy(const PrimState &s) const {
  return s.P / ((gamma_ - 1.0) * s.rho);
}

// f_K(p) and f_K'(p), Toro eqs. 4.6, 4.7 and 4.37.
void ExactRiemann::PressureFunction(double p, const PrimState &s, double c, double &f,
                                    double &df) const {
  const double g = gamma_;
  if (p > s.P) {
    // Shock branch.
    const double A = 2.0 / ((g + 1.0) * s.rho);
    const double B = (g - 1.0) / (g + 1.0) * s.P;
    const double q = std::sqrt(A / (p + B));
    f = (p - s.P) * q;
    df = (1.0 - 0.5 * (p - s.P) / (B + p)) * q;
  } else {
    // Rarefaction branch.
    const double prat = p / s.P;
    f = 2.0 * c / (g - 1.0) * (std::pow(prat, (g - 1.0) / (2.0 * g)) - 1.0);
    df = std::pow(prat, -(g + 1.0) / (2.0 * g)) / (s.rho * c);
  }
}

double ExactRiemann::SolvePStar() const {
  const double g = gamma_;
  const double g1 = (g - 1.0) / (2.0 * g);
  const double g3 = 2.0 * g / (g - 1.0);
  const double g4 = 2.0 / (g - 1.0);
  const double g5 = 2.0 / (g + 1.0);
  const double g6 = (g - 1.0) / (g + 1.0);
  const double g7 = (g - 1.0) / 2.0;
  const double du = R_.v - L_.v;

  // Adaptive initial guess (Toro sec. 4.3.2 / 9.5.1): PVRS, else two-rarefaction
  // (TRRS) or two-shock (TSRS) approximation.
  const double cup = 0.25 * (L_.rho + R_.rho) * (cL_ + cR_);
  const double ppv = std::max(0.0, 0.5 * (L_.P + R_.P) - 0.5 * du * cup);
  const double pmin = std::min(L_.P, R_.P);
  const double pmax = std::max(L_.P, R_.P);
  double p0;
  if (pmax / pmin <= 2.0 && ppv >= pmin && ppv <= pmax) {
    p0 = ppv;
  } else if (ppv < pmin) {
    const double pq = std::pow(L_.P / R_.P, g1);
    const double um = (pq * L_.v / cL_ + R_.v / cR_ + g4 * (pq - 1.0)) / (pq / cL_ + 1.0 / cR_);
    const double ptL = 1.0 + g7 * (L_.v - um) / cL_;
    const double ptR = 1.0 + g7 * (um - R_.v) / cR_;
    p0 = 0.5 * (L_.P * std::pow(std::max(ptL, 0.0), g3) + R_.P * std::pow(std::max(ptR, 0.0), g3));
  } else {
    const double geL = std::sqrt((g5 / L_.rho) / (g6 * L_.P + ppv));
    const double geR = std::sqrt((g5 / R_.rho) / (g6 * R_.P + ppv));
    p0 = (geL * L_.P + geR * R_.P - du) / (geL + geR);
  }
  if (!std::isfinite(p0) || p0 <= 0.0) p0 = 1e-6 * pmin;

  auto F = [&](double p, double &df) {
    double fL, dfL, fR, dfR;
    PressureFunction(p, L_, cL_, fL, dfL);
    PressureFunction(p, R_, cR_, fR, dfR);
    df = dfL + dfR;
    return fL + fR + du;
  };

  // Bracket the root: f is monotonically increasing, f(0) < 0 (no vacuum),
  // f -> +inf as p -> inf.
  double lo = 0.0;
  double hi = std::max(p0, pmax);
  double dtmp;
  for (int k = 0; F(hi, dtmp) < 0.0; ++k) {
    if (k > 2000 || !std::isfinite(hi))
      throw std::runtime_error("ExactRiemann: failed to bracket p*");
    lo = hi;
    hi *= 2.0;
  }
  double p = std::min(std::max(p0, lo), hi);
  if (p <= lo) p = 0.5 * (lo + hi);

  // Safeguarded Newton-Raphson: Newton step, bisection if it leaves the bracket.
  const double tol = 1e-12;
  for (int it = 0; it < 500; ++it) {
    double df;
    const double f = F(p, df);
    if (f == 0.0) return p;
    if (f < 0.0) lo = p; else hi = p;
    double pn = p - f / df;
    if (!std::isfinite(pn) || pn <= lo || pn >= hi) pn = 0.5 * (lo + hi);
    const double change = 2.0 * std::fabs(pn - p) / (pn + p); // Toro's CHA
    p = pn;
    if (change < tol) return p;
    if (hi - lo <= 4e-16 * hi) return p;
  }
  throw std::runtime_error("ExactRiemann: Newton iteration for p* did not converge");
}

// Sampling of the self-similar solution, Toro sec. 4.5 (Figs. 4.14, 4.15).
PrimState ExactRiemann::Sample(double xi) const {
  const double g = gamma_;
  const double g1 = (g - 1.0) / (2.0 * g);
  const double g2 = (g + 1.0) / (2.0 * g);
  const double g3 = 2.0 * g / (g - 1.0);
  const double g4 = 2.0 / (g - 1.0);
  const double g5 = 2.0 / (g + 1.0);
  const double g6 = (g - 1.0) / (g + 1.0);
  const double g7 = (g - 1.0) / 2.0;
  const double ps = pstar_, us = vstar_;

  if (xi <= us) {
    // Left of the contact discontinuity.
    const double pr = ps / L_.P;
    if (ps > L_.P) {
      // Left shock.
      const double SL = L_.v - cL_ * std::sqrt(g2 * pr + g1);
      if (xi <= SL) return L_;
      return PrimState{L_.rho * (pr + g6) / (pr * g6 + 1.0), us, ps};
    }
    // Left rarefaction.
    const double SHL = L_.v - cL_;
    if (xi <= SHL) return L_;
    const double cmL = cL_ * std::pow(pr, g1);
    const double STL = us - cmL;
    if (xi > STL) return PrimState{L_.rho * std::pow(pr, 1.0 / g), us, ps};
    const double c = g5 * (cL_ + g7 * (L_.v - xi));
    return PrimState{L_.rho * std::pow(c / cL_, g4), g5 * (cL_ + g7 * L_.v + xi),
                     L_.P * std::pow(c / cL_, g3)};
  }
  // Right of the contact discontinuity.
  const double pr = ps / R_.P;
  if (ps > R_.P) {
    // Right shock.
    const double SR = R_.v + cR_ * std::sqrt(g2 * pr + g1);
    if (xi >= SR) return R_;
    return PrimState{R_.rho * (pr + g6) / (pr * g6 + 1.0), us, ps};
  }
  // Right rarefaction.
  const double SHR = R_.v + cR_;
  if (xi >= SHR) return R_;
  const double cmR = cR_ * std::pow(pr, g1);
  const double STR = us + cmR;
  if (xi <= STR) return PrimState{R_.rho * std::pow(pr, 1.0 / g), us, ps};
  const double c = g5 * (cR_ - g7 * (R_.v - xi));
  return PrimState{R_.rho * std::pow(c / cR_, g4), g5 * (-cR_ + g7 * R_.v + xi),
                   R_.P * std::pow(c / cR_, g3)};
}

} // namespace spmhd
