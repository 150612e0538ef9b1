#pragma once
// The chi-square distribution, for NEES consistency bounds: a consistent estimator's NEES over k
// dimensions is chi-square with k degrees of freedom.

namespace milepost {

// P(X <= x) for X ~ chi-square(dof); dof > 0.
double chi_square_cdf(double x, double dof);
// The x with chi_square_cdf(x, dof) == p, for 0 < p < 1.
double chi_square_quantile(double p, double dof);

}  // namespace milepost
