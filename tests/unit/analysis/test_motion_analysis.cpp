// Verify that the time-series motion analysis (analysis/motion_analysis.hpp) gives the known
// answers on synthetic motions: the marker period of a non-uniform (Jeffery) rotation, the
// fallback period of ζ, a centred moving average that removes a full-period oscillation exactly,
// Eq. 7.8's τ on an exponential decay (raw, and through the moving average with its known
// sinh(x)/x shift), and the regime of a synthetic ζ/ξ/axis history of each regime of the header.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "analysis/motion_analysis.hpp"

using namespace capsim::analysis;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

/// A synthetic history: the axis direction, the apex angle ξ and the marker's in-plane angle
/// (degrees, about the centroid) as functions of t.
struct Motion {
  std::function<double(double)> zeta = [](double) { return 90.0; };     ///< ζ(t), degrees
  std::function<double(double)> in_plane = [](double) { return 0.0; };  ///< axis' in-plane direction, degrees
  std::function<double(double)> xi = [](double) { return 90.0; };
  std::function<double(double)> marker = [](double t) { return -30.0 * t; };
  std::function<double(double)> Dxy = [](double) { return 0.3; };
  /// side of the shear plane the axis points to (+1 above, −1 below): axis_z = side · cos ζ
  std::function<double(double)> side = [](double) { return 1.0; };
  double D13_0 = 1.0 / 3.0;  ///< initial shape: a/b = 2 spheroid
};

MotionSeries sample(const Motion& m, double t_end, double dt = 0.05) {
  MotionSeries s;
  const long n = std::lround(t_end / dt);
  for (long i = 0; i <= n; ++i) {
    const double t = i * dt, z = m.zeta(t) * kDeg, p = m.in_plane(t) * kDeg;
    s.t.push_back(t);
    s.zeta_deg.push_back(m.zeta(t));
    s.axis_x.push_back(std::sin(z) * std::cos(p));
    s.axis_y.push_back(std::sin(z) * std::sin(p));
    s.axis_z.push_back(m.side(t) * std::cos(z));
    s.xi_deg.push_back(m.xi(t));
    s.marker_angle_deg.push_back(std::remainder(m.marker(t), 360.0));  // as atan2 writes it
    s.Dxy.push_back(m.Dxy(t));
    s.D13.push_back(i == 0 ? m.D13_0 : 0.3);
    s.energy.push_back(0.1 + 0.01 * std::cos(4 * std::numbers::pi * t / 12.0));
    s.D12.push_back(0.3), s.D23.push_back(0.05), s.Lz.push_back(0.8);
  }
  return s;
}

/// Jeffery's orbit in the shear plane (u = y e_x, aspect ratio r): tan φ = cot(ωt)/r with
/// ω = 1/(r + 1/r), so the axis starts along e_y and turns clockwise, period 2π(r + 1/r).
/// Written φ = 90° − χ with tan χ = r tan(ωt), χ continuous (it equals ωt at multiples of π/2).
double jeffery_phi_deg(double t, double r) {
  const double u = t / (r + 1 / r);
  const double chi =
      std::atan2(r * std::sin(u), std::cos(u)) + 2 * std::numbers::pi * std::round(u / (2 * std::numbers::pi));
  return 90.0 - chi / kDeg;
}

Motion tumbling(double r) {
  Motion m;
  m.in_plane = [r](double t) { return jeffery_phi_deg(t, r); };
  m.marker = [r](double t) { return jeffery_phi_deg(t, r) - 90.0; };  // e'_x ⊥ the axis, body-fixed
  return m;
}

std::string regime_of(const Motion& m, double t_end) { return analyze_motion(sample(m, t_end)).regime; }
}  // namespace

TEST(MotionAnalysis, MarkerPeriodOfAJefferyRotation) {
  const double r = 2, T = 2 * std::numbers::pi * (r + 1 / r);
  const MotionAnalysis a = analyze_motion(sample(tumbling(r), 3.2 * T));
  EXPECT_EQ(a.period_source, "marker");
  EXPECT_EQ(a.marker_turns, 3);
  EXPECT_NEAR(a.period, T, 1e-7 * T);  // linear interpolation of the unwrapped angle: 5e-9 measured
  const std::vector<double> turns =
      full_turn_times(sample(tumbling(r), 3.2 * T).t, sample(tumbling(r), 3.2 * T).marker_angle_deg);
  ASSERT_EQ(turns.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(turns[k], (k + 1) * T, 3e-7 * T);  // 1.2e-7 T measured
}

TEST(MotionAnalysis, PeriodFallsBackToZetaWhenTheMarkerDoesNotTurn) {
  Motion m;
  m.marker = [](double t) { return 20.0 * std::sin(t); };  // oscillates, never a full turn
  m.zeta = [](double t) { return 60.0 + 10.0 * std::sin(2 * std::numbers::pi * t / 7.0); };
  const MotionAnalysis a = analyze_motion(sample(m, 70));
  EXPECT_EQ(a.marker_turns, 0);
  EXPECT_EQ(a.period_source, "zeta");
  EXPECT_NEAR(a.period, 7.0, 1e-6);
  EXPECT_NEAR(dominant_period(sample(m, 70).t, sample(m, 70).zeta_deg), 7.0, 1e-6);
}

TEST(MotionAnalysis, MovingAverageRemovesAFullPeriodOscillation) {
  // x = 2 + 0.1 t + sin(2πt/T), T = 6 = 120 samples: the trapezoid average of the sampled sine
  // over whole periods is zero, the linear part is reproduced exactly; NaN within T/2 of the ends.
  std::vector<double> t, x;
  for (int i = 0; i <= 600; ++i) {
    t.push_back(0.05 * i);
    x.push_back(2 + 0.1 * t.back() + std::sin(2 * std::numbers::pi * t.back() / 6.0));
  }
  const std::vector<double> m = centred_moving_average(t, x, 6.0);
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 3 - 1e-9 || t[i] > 27 + 1e-9) {
      EXPECT_TRUE(std::isnan(m[i])) << t[i];
      continue;
    }
    EXPECT_NEAR(m[i], 2 + 0.1 * t[i], 1e-12) << t[i];
  }
}

TEST(MotionAnalysis, ConvergenceTimeOfAnExponentialDecayIsTauLnTen) {
  // y = y∞ + (y0 − y∞) e^{−t/τ0}: Eq. 7.8 gives τ = τ0 ln 10 (linear interpolation: O(dt²)).
  std::vector<double> t, y;
  for (int i = 0; i <= 20000; ++i) {
    t.push_back(0.01 * i);
    y.push_back(90 - 45 * std::exp(-t.back() / 20.0));
  }
  EXPECT_NEAR(convergence_time(t, y, 45, 90), 20 * std::log(10.0), 2e-6);  // 3.5e-7 measured
  EXPECT_NEAR(convergence_time(t, y, 45, 90, 0.01), 20 * std::log(100.0), 2e-6);
}

TEST(MotionAnalysis, ConvergenceTimeOfAnOscillatingDecayUsesThePeriodAverage) {
  // ζ = 80 − 35 e^{−t/τ0} + 5 sin(2πt/T), T = 12 (the marker's), τ0 = 20: the raw ζ never stays in
  // the 10 % band (± 3.5°); its moving average is 80 − 35 e^{−t/τ0} sinh(x)/x, x = T/2τ0, so
  // τ_ζ = τ0 (ln 10 + ln(sinh x / x)). The axis swings (no turn) and stays above the shear plane
  // (ζ < 85°): wobbling (the seed's ζ_max < 90°).
  const double tau0 = 20, T = 12;
  Motion m;
  m.marker = [T](double t) { return -360.0 * t / T; };
  m.zeta = [&](double t) { return 80 - 35 * std::exp(-t / tau0) + 5 * std::sin(2 * std::numbers::pi * t / T); };
  m.xi = [&](double t) { return 60 - 15 * std::exp(-t / (2 * tau0)) + 5 * std::sin(2 * std::numbers::pi * t / T); };
  m.in_plane = [T](double t) { return 30 + 10 * std::sin(2 * std::numbers::pi * t / T); };
  const MotionSeries s = sample(m, 400);
  const MotionAnalysis a = analyze_motion(s);
  EXPECT_EQ(a.regime, "wobbling") << a.reason;
  EXPECT_NEAR(a.period, T, 1e-9);
  auto expected = [&](double tau) {
    const double x = T / (2 * tau);
    return tau * (std::log(10.0) + std::log(std::sinh(x) / x));
  };
  // ξ∞ from the finite run sits 9e-4° below 60 (e^{−t/2τ0} is not gone at t = 376–400), which
  // moves τ_ξ by −0.022 (measured −0.0224); τ_ζ is 1e-5 off.
  EXPECT_NEAR(a.tau_zeta, expected(tau0), 1e-6 * expected(tau0));
  EXPECT_NEAR(a.tau_xi, expected(2 * tau0), 4e-4 * expected(2 * tau0));
  EXPECT_TRUE(std::isnan(convergence_time(s.t, s.zeta_deg, 45, a.zeta_mean_deg)));  // raw: never settles in the band
}

TEST(MotionAnalysis, RegimesOfSyntheticHistories) {
  const double T = 12;  // marker period (uniform tank-treading) unless the case says otherwise
  Motion base;
  base.marker = [T](double t) { return -360.0 * t / T; };

  EXPECT_EQ(regime_of(tumbling(2), 60), "tumbling");

  Motion swinging = base;  // axis and apex in the shear plane, axis oscillating about 25°
  swinging.in_plane = [T](double t) { return 25 + 8 * std::sin(4 * std::numbers::pi * t / T); };
  EXPECT_EQ(regime_of(swinging, 60), "swinging");

  Motion rolling = base;  // prolate, long axis on the vorticity axis, apex stays there
  rolling.zeta = [](double) { return 0.0; };
  rolling.xi = [](double t) { return 1 + std::sin(t); };
  EXPECT_EQ(regime_of(rolling, 60), "rolling");

  Motion oblate_rolling = base;  // seed §7.3.1, Ca_s ≥ 1.5: v3 in the shear plane, A3 on e_z
  oblate_rolling.zeta = [](double) { return 90.0; };
  oblate_rolling.in_plane = [](double) { return -40.0; };
  oblate_rolling.xi = [](double) { return 0.5; };
  EXPECT_EQ(regime_of(oblate_rolling, 60), "rolling");

  Motion wobbling = base;  // axis precesses about e_z (turns with the body), ζ between 27° and 43°
  wobbling.zeta = [T](double t) { return 35 + 8 * std::sin(4 * std::numbers::pi * t / T); };
  wobbling.in_plane = [T](double t) { return -360.0 * t / T; };
  wobbling.xi = [T](double t) { return 38 + 8 * std::sin(4 * std::numbers::pi * t / T); };
  EXPECT_EQ(regime_of(wobbling, 60), "wobbling");

  Motion osc = base;  // axis oscillates about the shear plane and about 30° in it; membrane turns
  osc.zeta = [T](double t) { return 75 + 15 * std::sin(4 * std::numbers::pi * t / T); };  // 90° at t = T/8 + kT/2
  osc.side = [T](double t) {
    return std::sin(2 * std::numbers::pi * (t - T / 8) / T) >= 0 ? 1.0 : -1.0;
  };  // crosses there
  osc.in_plane = [T](double t) { return 30 + 10 * std::sin(2 * std::numbers::pi * t / T); };
  osc.xi = [T](double t) { return 50 + 20 * std::sin(2 * std::numbers::pi * t / T); };
  EXPECT_EQ(regime_of(osc, 60), "oscillating-swinging");
  Motion touching = osc;  // the same ζ(t), but the tip comes back on the side it came from
  touching.side = [](double) { return 1.0; };
  EXPECT_EQ(regime_of(touching, 60), "wobbling");

  // The tip loops about a point off e_z and stays above the shear plane (ζ in [25°, 66°], the
  // axis' in-plane direction within ±7°): capsim's C2SK at Ca_s = 0.9, ζ0 = 45° (P1, s = 3).
  // The seed's ζ_max < 90° (Fig. 6.10a): wobbling, although the axis does not turn.
  Motion offset_loop = base;
  offset_loop.zeta = [T](double t) { return 45.5 + 20.5 * std::sin(2 * std::numbers::pi * t / T); };
  offset_loop.in_plane = [T](double t) { return -160 + 7 * std::cos(2 * std::numbers::pi * t / T); };
  offset_loop.xi = [T](double t) { return 41 + 12 * std::sin(2 * std::numbers::pi * t / T); };
  EXPECT_EQ(regime_of(offset_loop, 60), "wobbling");

  // Seed §7.3.1's oblate "wobbling" at Ca_s = 0.9 (M3 a little off the plane, A3 precessing at
  // 44° ± 12°): chapter 6's oscillating-swinging, the name this analysis uses.
  Motion ch7 = base;
  ch7.zeta = [T](double t) { return 88 + 2 * std::sin(4 * std::numbers::pi * t / T); };
  ch7.in_plane = [T](double t) { return 20 + 8 * std::sin(4 * std::numbers::pi * t / T); };
  ch7.xi = [T](double t) { return 44 + 12 * std::sin(2 * std::numbers::pi * t / T); };
  ch7.side = [T](double t) {
    return std::sin(2 * std::numbers::pi * (t - T / 8) / T) >= 0 ? 1.0 : -1.0;
  };  // "oscillates about the shear plane"
  EXPECT_EQ(regime_of(ch7, 60), "oscillating-swinging");

  Motion sphere = base;  // tank-treading sphere: steady shape, axis e'_z = e_z
  sphere.D13_0 = 0;
  sphere.zeta = [](double) { return 0.0; };
  sphere.xi = [](double) { return 0.0; };
  EXPECT_EQ(regime_of(sphere, 60), "tank-treading");
  sphere.Dxy = [](double t) { return 0.3 + 0.01 * std::sin(t); };
  EXPECT_EQ(regime_of(sphere, 60), "unsettled");

  Motion drifting = wobbling;  // ζ still rising 0.45°/γ̇t at the end: the period means drift
  drifting.zeta = [T](double t) {
    return 20 + 45 * (1 - std::exp(-t / 100)) + 8 * std::sin(4 * std::numbers::pi * t / T);
  };
  EXPECT_EQ(regime_of(drifting, 60), "unsettled");
  EXPECT_EQ(regime_of(tumbling(2), 20), "unsettled");  // 1.3 periods
}

TEST(MotionAnalysis, SeriesFromATableNamesAMissingColumn) {
  const std::vector<std::string> cols = {"t", "marker_angle_deg", "zeta_deg"};
  try {
    motion_series(cols, {{0, 0, 0}});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'xi_deg'"), std::string::npos) << e.what();
  }
}

TEST(MotionAnalysis, JsonWritesNullForMissingNumbers) {
  const MotionAnalysis a = analyze_motion(sample(tumbling(2), 20));  // unsettled: τ = NaN
  const std::string j = motion_json(a, false);
  EXPECT_NE(j.find("\"regime\": \"unsettled\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"tau_zeta\": null"), std::string::npos) << j;
  EXPECT_EQ(j.find("nan"), std::string::npos) << j;
}

TEST(MotionAnalysis, JsonReportStartsWithTheSummaryFieldsUnderTheSameKeys) {
  const MotionAnalysis a = analyze_motion(sample(tumbling(2), 20));
  const nlohmann::ordered_json summary = nlohmann::ordered_json::parse(motion_summary(a).dump());  // NaN → null
  const nlohmann::ordered_json report = nlohmann::ordered_json::parse(motion_json(a, false));
  auto key = report.begin();
  for (const auto& [name, value] : summary.items()) {
    ASSERT_NE(key, report.end());
    EXPECT_EQ(key.key(), name);
    EXPECT_EQ(key.value(), value) << name;
    ++key;
  }
  EXPECT_TRUE(report.contains("equilibrium"));
  EXPECT_FALSE(report.contains("reason"));
}
