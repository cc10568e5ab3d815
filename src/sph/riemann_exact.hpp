// Exact Riemann solver for the 1D Euler equations of an ideal (polytropic) gas.
// Follows E. F. Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics",
// 3rd ed. (Springer, 2009), chapter 4: pressure functions f_L, f_R (sec. 4.2-4.3),
// Newton-Raphson iteration for p* (sec. 4.3.2) and sampling of the self-similar
// solution (sec. 4.5).
#pragma once

namespace spmhd {

// Primitive state: density, velocity, pressure.
struct PrimState {
  double rho, v, P;
};

class ExactRiemann {
public:
  // Throws std::invalid_argument for non-positive (or non-finite) rho/P or
  // gamma <= 1, std::runtime_error when the data generate vacuum.
  ExactRiemann(const PrimState &left, const PrimState &right, double gamma);

  double PStar() const;
  double VStar() const;

  // Solution at similarity coordinate xi = (x - x0)/t  (t > 0).
  PrimState Sample(double xi) const;

  // Convenience: specific internal energy P/((gamma-1) rho).
  double InternalEnergy(const PrimState &s) const;

private:
  // Pressure function f_K(p) and its derivative for one side (Toro eq. 4.6/4.7, 4.37).
  void PressureFunction(double p, const PrimState &s, double c, double &f,
                        double &df) const;
  double SolvePStar() const;

  PrimState L_, R_;
  double gamma_;
  double cL_, cR_;
  double pstar_, vstar_;
};

} // namespace spmhd
