#pragma once
// When a level's L-BFGS fit has stopped improving significantly (docs/synthesis.md, Method): once the last
// `window` iterations together lowered the Poisson deviance by less than `window` units. L-BFGS moves along
// up to `window` directions over its memory, and a move that fits only noise gains chi^2_1, one unit on
// average; so a window that gains less than one unit per iteration gains what fitting noise gains. Judged
// over the window rather than per iteration: on few photons the gains come in bursts (the 150 % noise row
// of the degradation study: three iterations below one unit, then several of 5-15 units), and a rule on
// three small iterations in a row ended such levels in a lull.

#include <deque>

namespace umbra::recon::synthesis {

class SignificanceStop {
 public:
  // unit: one unit of deviance in the objective's scale (1/D0 for the normalised objective).
  SignificanceStop(double unit, int window) : unit_(unit), window_(window) {}

  // Takes one iteration's decrease of the objective; true once the last `window` decreases together are
  // below `window` units (never before `window` iterations).
  bool Converged(double decrease) {
    gains_.push_back(decrease);
    if (static_cast<int>(gains_.size()) > window_) gains_.pop_front();
    return static_cast<int>(gains_.size()) == window_ && WindowGainUnits() < window_;
  }

  // The deviance (in units) gained over the last `window` iterations, or fewer if not that many yet.
  double WindowGainUnits() const {
    double sum = 0;
    for (double g : gains_) sum += g;
    return sum / unit_;
  }

 private:
  double unit_;
  int window_;
  std::deque<double> gains_;
};

}  // namespace umbra::recon::synthesis
