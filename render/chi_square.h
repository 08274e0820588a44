// The chi-square quantile POV-Ray's adaptive samplers stop by (media methods 1 and 2, focal
// blur): how far a sample variance may go before more samples are taken.
#pragma once

namespace solidray {

// x with Q(df/2, x/2) = y: the point the chi-square distribution with df degrees of freedom
// exceeds with probability y (POV-Ray's chdtri). 0 for y >= 1, a huge value for y <= 0.
double inverse_chi_square_complement(double df, double y);

}  // namespace solidray
