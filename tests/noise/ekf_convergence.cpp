// The convergence study of docs/noise-and-ekf.md: the EKF calibrator (re-linearised, and
// plain iterated) against batch least squares on the same simulated sessions, as a function
// of the number of steps and of the dwell time. Writes one CSV:
//   study,x,parameter,ekf_rms_err,ekf_sigma,plain_rms_err,plain_sigma,batch_rms_err,batch_sigma
// study "steps": x = steps used so far (24-step sessions, 10 s dwells);
// study "dwell": x = dwell time of every step (24 steps), final values.
// rms_err is over R seeded sessions (truth known), sigma the mean reported 1σ.
// Usage: ekf_convergence OUT.csv [sessions=20] [K m/s³/√Hz = 5e-5]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "calibration/noise/ekf_calibrator.hpp"
#include "tests/noise/session_sim.hpp"

using namespace calstand::noise;
using calstand::calibration::kParameterNames;
using calstand::calibration::Vector9d;

namespace {

struct Acc {
  Vector9d err2 = Vector9d::Zero(), sig = Vector9d::Zero();
  int n = 0;
  void add(const Vector9d& est, const Vector9d& truth, const Vector9d& sigma) {
    err2 += (est - truth).cwiseAbs2();
    sig += sigma;
    ++n;
  }
  double rms(int j) const { return n ? std::sqrt(err2(j) / n) : NAN; }
  double sigma(int j) const { return n ? sig(j) / n : NAN; }
};

EkfOptions opts(const sim::SessionSpec& s, bool relinearize) {
  EkfOptions o;
  o.sample_rate_hz = s.rate_hz;
  o.gravity_mps2 = s.g;
  for (auto& t : o.acc_noise) {
    t.white = s.white;
    t.random_walk = s.random_walk;
  }
  o.relinearize = relinearize;
  return o;
}

void row(std::ofstream& out, const char* study, double x, int j, const Acc& e, const Acc& p,
         const Acc& b) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s,%g,%s,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e\n", study, x,
                kParameterNames[static_cast<std::size_t>(j)], e.rms(j), e.sigma(j), p.rms(j),
                p.sigma(j), b.rms(j), b.sigma(j));
  out << buf;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: ekf_convergence OUT.csv [sessions] [K]\n");
    return 2;
  }
  const int R = argc > 2 ? std::atoi(argv[2]) : 20;
  std::ofstream out(argv[1]);
  out << "study,x,parameter,ekf_rms_err,ekf_sigma,plain_rms_err,plain_sigma,batch_rms_err,batch_"
         "sigma\n";
  const sim::Truth truth = sim::default_truth();
  sim::SessionSpec base;
  base.white = 1e-3;        // m/s²/√Hz, a tactical-grade MEMS accelerometer
  base.random_walk = 5e-5;  // m/s³/√Hz: ~1e-3 m/s² of bias wander over a 6-minute session
  if (argc > 3) base.random_walk = std::atof(argv[3]);

  // Study 1: against the number of steps.
  std::vector<Acc> e(25), p(25), b(25);
  for (int r = 0; r < R; ++r) {
    sim::SessionSpec s = base;
    s.seed = 100 + static_cast<unsigned>(r);
    const auto steps = sim::simulate(s, truth);
    AccelerometerEkf ekf(opts(s, true)), plain(opts(s, false));
    for (int k = 1; k <= s.steps; ++k) {
      const auto& st = steps[static_cast<std::size_t>(k - 1)];
      ekf.add_step(st.samples, st.f_body, st.t_start_s);
      plain.add_step(st.samples, st.f_body, st.t_start_s);
      e[static_cast<std::size_t>(k)].add(ekf.theta(), truth.theta, ekf.sigma());
      p[static_cast<std::size_t>(k)].add(plain.theta(), truth.theta, plain.sigma());
      if (k >= 10) {
        const sim::BatchResult br =
            sim::batch_ls(steps, static_cast<std::size_t>(k), s.white, s.rate_hz, s.g);
        b[static_cast<std::size_t>(k)].add(br.theta, truth.theta, br.sigma());
      }
    }
  }
  for (int k = 1; k <= base.steps; ++k)
    for (int j = 0; j < 9; ++j)
      row(out, "steps", k, j, e[static_cast<std::size_t>(k)], p[static_cast<std::size_t>(k)],
          b[static_cast<std::size_t>(k)]);

  // Study 2: against the dwell time of each step (24 steps).
  for (double dwell : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
    Acc ed, pd, bd;
    for (int r = 0; r < R; ++r) {
      sim::SessionSpec s = base;
      s.dwell_s = dwell;
      s.seed = 500 + static_cast<unsigned>(r);
      const auto steps = sim::simulate(s, truth);
      AccelerometerEkf ekf(opts(s, true)), plain(opts(s, false));
      for (const auto& st : steps) {
        ekf.add_step(st.samples, st.f_body, st.t_start_s);
        plain.add_step(st.samples, st.f_body, st.t_start_s);
      }
      ed.add(ekf.theta(), truth.theta, ekf.sigma());
      pd.add(plain.theta(), truth.theta, plain.sigma());
      const sim::BatchResult br = sim::batch_ls(steps, steps.size(), s.white, s.rate_hz, s.g);
      bd.add(br.theta, truth.theta, br.sigma());
    }
    for (int j = 0; j < 9; ++j) row(out, "dwell", dwell, j, ed, pd, bd);
  }
  return 0;
}
