#pragma once
// The noise model: a seeded normal generator whose stream is fixed by this file alone
// (splitmix64 + Box-Muller), so "same seed, same bytes" holds across standard libraries, unlike
// std::normal_distribution; and the first-order Gauss-Markov process driven by it.
#include <cmath>
#include <cstdint>

namespace milepost {

class GaussianNoise {
 public:
  explicit GaussianNoise(uint64_t seed) : state_(seed ^ 0x6a09e667f3bcc909ULL) {}

  // Uniform in (0, 1).
  double uniform() {
    return (static_cast<double>(next() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }

  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double phi = 2.0 * M_PI * uniform();
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return r * std::cos(phi);
  }

  double normal(double sigma) { return sigma * normal(); }

 private:
  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// A first-order Gauss-Markov (Ornstein-Uhlenbeck) process with stationary std dev `sigma` and
// correlation time `tau` (0: white), advanced in steps of `dt`: the simulated driver's slow
// steering and speed noise, the yaw-rate experiment's stand-in for the ESKF's errors. It starts
// at zero (a process just switched on) or with a draw from its stationary distribution.
class GaussMarkov {
 public:
  enum class Start { Zero, Stationary };
  GaussMarkov(double sigma, double tau, double dt, Start start = Start::Zero)
      : sigma_(sigma),
        phi_(tau > 0.0 ? std::exp(-dt / tau) : 0.0),
        drive_(sigma * std::sqrt(1.0 - phi_ * phi_)),
        draw_first_(start == Start::Stationary) {}
  double step(GaussianNoise& noise) {
    if (draw_first_) {
      draw_first_ = false;
      value_ = sigma_ * noise.normal();
    } else {
      value_ = phi_ * value_ + drive_ * noise.normal();
    }
    return value_;
  }
  double value() const { return value_; }

 private:
  double sigma_;
  double phi_;
  double drive_;
  bool draw_first_;
  double value_ = 0.0;
};

}  // namespace milepost
