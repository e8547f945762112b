// Elementwise functions of the C library's math (std::sin, std::atan2, ...), for the numbers a result depends
// on outside the closed loop: reference paths and the optimizer's log-scaled coordinates. numpy computes
// these with SIMD kernels that change between its releases (np.arctan2 moves by 1 ulp on most infinity-path
// chords from numpy 1.26 to 2.x), and a 1-ulp change of a reference sample sends a tuning elsewhere; the C
// library's results do not depend on what Python packages are installed. Angles are in [rad].
#pragma once

#include <Eigen/Core>

namespace fpid::libm {

using Array = Eigen::ArrayXd;
using In = Eigen::Ref<const Eigen::ArrayXd>;

Array sin(const In& x);
Array cos(const In& x);
Array exp10(const In& x);  // 10^x
Array log10(const In& x);
Array atan2(const In& y, const In& x);  // sizes must match (std::invalid_argument otherwise)
Array hypot(const In& x, const In& y);

}  // namespace fpid::libm
