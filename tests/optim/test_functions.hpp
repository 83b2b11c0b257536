// Standard test functions for tests/optim (shifted so that no optimizer gains from starting at
// the box centre). Sphere and Rastrigin have their minimum 0 at `shift(n)`; Rosenbrock at 1.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "mms/core/angles.hpp"

namespace mms::test {

/// A fixed, irregular optimum inside [-5, 5]^n: 0.37 (i + 1) - 1.1 wrapped into [-4, 4].
inline double shift_of(Eigen::Index i)
{
    const double s = 0.37 * static_cast<double>(i + 1) - 1.1;
    return std::fmod(s + 4.0, 8.0) - 4.0;
}

inline double sphere(const Eigen::VectorXd& x)
{
    double s = 0.0;
    for (Eigen::Index i = 0; i < x.size(); ++i) s += (x[i] - shift_of(i)) * (x[i] - shift_of(i));
    return s;
}

inline double rosenbrock(const Eigen::VectorXd& x)
{
    double s = 0.0;
    for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
        s += 100.0 * (x[i + 1] - x[i] * x[i]) * (x[i + 1] - x[i] * x[i]) + (1.0 - x[i]) * (1.0 - x[i]);
    return s;
}

inline double rastrigin(const Eigen::VectorXd& x)
{
    double s = 10.0 * static_cast<double>(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) {
        const double z = x[i] - shift_of(i);
        s += z * z - 10.0 * std::cos(mms::two_pi * z);
    }
    return s;
}

inline double ellipsoid(const Eigen::VectorXd& x)
{
    double s = 0.0;
    for (Eigen::Index i = 0; i < x.size(); ++i) s += static_cast<double>(i + 1) * x[i] * x[i];
    return s;
}

inline double schwefel_1_2(const Eigen::VectorXd& x)
{
    double s = 0.0, c = 0.0;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
        c += x[i];
        s += c * c;
    }
    return s;
}

} // namespace mms::test
