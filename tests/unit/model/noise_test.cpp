// Sensing noise: a function of (seed, agent, step, neighbour) only, whatever the call order;
// unit bearings; the tangent-plane angle has the standard deviation that was asked; zero noise
// is the identity.
#include "sextant/model/noise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

#include "keyed_random.h"
#include "sextant/model/world.h"
#include "support/frameworks.h"

namespace sextant {
namespace {

using testing::random_rotation;
using testing::random_unit;

// An orthonormal basis of the tangent plane at g (columns).
Eigen::MatrixXd tangent_basis(const Eigen::VectorXd& g) {
  const int d = static_cast<int>(g.size());
  Eigen::MatrixXd A(d, d);
  A.col(0) = g;
  A.rightCols(d - 1) = Eigen::MatrixXd::Identity(d, d).leftCols(d - 1);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  return Q.rightCols(d - 1);
}

// Logarithm of the unit sphere at g: the tangent vector xi with exp_g(xi) = h.
Eigen::VectorXd sphere_log(const Eigen::VectorXd& g, const Eigen::VectorXd& h) {
  const Eigen::VectorXd t = project(g, h);
  const double angle = std::atan2(t.norm(), g.dot(h));
  return t.norm() > 0.0 ? Eigen::VectorXd(angle * t / t.norm()) : Eigen::VectorXd(0.0 * g);
}

TEST(Unit, NoiseIsAFunctionOfTheKeyWhateverTheCallOrder) {
  using Key = std::tuple<int, int, int, int>;
  std::vector<Key> keys;
  for (int agent = 0; agent < 5; ++agent) {
    for (int step = 0; step < 6; ++step) {
      for (int neighbour = 0; neighbour < 4; ++neighbour) {
        for (int index = 0; index < 3; ++index) keys.emplace_back(agent, step, neighbour, index);
      }
    }
  }
  std::vector<double> forward;
  for (const Key& k : keys) {
    forward.push_back(keyed_normal(7, std::get<0>(k), std::get<1>(k), std::get<2>(k),
                                   std::get<3>(k)));
  }
  std::mt19937_64 rng(701);
  std::vector<int> order(keys.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::shuffle(order.begin(), order.end(), rng);
  for (int i : order) {
    const Key& k = keys[i];
    EXPECT_EQ(keyed_normal(7, std::get<0>(k), std::get<1>(k), std::get<2>(k), std::get<3>(k)),
              forward[i]);
  }
  // Distinct keys give distinct draws; another seed gives other draws.
  std::vector<double> sorted = forward;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  int same = 0;
  for (size_t i = 0; i < keys.size(); ++i) {
    const Key& k = keys[i];
    same += keyed_normal(8, std::get<0>(k), std::get<1>(k), std::get<2>(k), std::get<3>(k)) ==
            forward[i];
  }
  EXPECT_EQ(same, 0);
}

TEST(Unit, NoiseSensingIsTheSameInAnyOrderOfAgents) {
  std::mt19937_64 rng(702);
  const Formation f = testing::random_rigid_formation(rng, 3, 6, 2);
  std::vector<Eigen::MatrixXd> Q;
  for (int i = 0; i < 6; ++i) Q.push_back(random_rotation(rng, 3, 1.0));
  Scenario s = testing::make_scenario(f, Law::kFrameless,
                                      testing::random_configuration(rng, 3, 6, 2.0), Q, 0.01, 1.0);
  s.noise.bearing_std_rad = 0.02;
  s.noise.orientation_std_rad = 0.01;
  s.noise.seed = 99;
  const WorldModel a(s), b(s);
  std::vector<std::vector<NeighbourMeasurement>> forward(6), backward(6);
  for (int i = 0; i < 6; ++i) forward[i] = a.sense(i);
  for (int i = 5; i >= 0; --i) backward[i] = b.sense(i);
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(forward[i].size(), backward[i].size());
    for (size_t k = 0; k < forward[i].size(); ++k) {
      EXPECT_TRUE(testing::same(forward[i][k].g_B, backward[i][k].g_B));
      EXPECT_TRUE(testing::same(forward[i][k].R_B_Bj, backward[i][k].R_B_Bj));
      // Sensed twice at the same step: the same; the noise is really there.
      EXPECT_TRUE(testing::same(a.sense(i)[k].g_B, forward[i][k].g_B));
      const Eigen::VectorXd truth = Q[i].transpose() *
          (a.state().positions.col(forward[i][k].neighbour) - a.state().positions.col(i))
              .normalized();
      EXPECT_GT((forward[i][k].g_B - truth).norm(), 0.0);
    }
  }
}

TEST(Unit, NoiseZeroStdReturnsTheInputExactly) {
  std::mt19937_64 rng(703);
  const NoiseModel quiet;  // both std 0
  EXPECT_FALSE(quiet.active());
  for (int d : {2, 3}) {
    const Eigen::VectorXd g = random_unit(rng, d);
    const Eigen::MatrixXd R = random_rotation(rng, d, M_PI);
    EXPECT_TRUE(testing::same(noisy_bearing(quiet, 1, 2, 3, g), g));
    EXPECT_TRUE(testing::same(noisy_rotation(quiet, 1, 2, 3, R), R));
  }
}

TEST(Unit, NoiseBearingsAreUnitAndRotationsInSOd) {
  std::mt19937_64 rng(704);
  NoiseModel model;
  model.bearing_std_rad = 0.5;
  model.orientation_std_rad = 0.5;
  for (int d : {2, 3}) {
    for (int step = 0; step < 500; ++step) {
      const Eigen::VectorXd g = random_unit(rng, d);
      EXPECT_NEAR(noisy_bearing(model, 0, step, 1, g).norm(), 1.0, 1e-15);
      const Eigen::MatrixXd R = noisy_rotation(model, 0, step, 1, random_rotation(rng, d, M_PI));
      EXPECT_LT((R.transpose() * R - Eigen::MatrixXd::Identity(d, d)).norm(), 1e-14);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    }
  }
}

TEST(Unit, NoiseTangentAngleHasTheStdAsked) {
  // xi = P(g) n, n ~ N(0, sigma^2 I): each tangent coordinate of log_g(g') is N(0, sigma^2).
  const int samples = 20000;
  std::mt19937_64 rng(705);
  for (int d : {2, 3}) {
    for (double sigma : {0.001, 0.05}) {
      NoiseModel model;
      model.bearing_std_rad = sigma;
      model.seed = 5;
      const Eigen::VectorXd g = random_unit(rng, d);
      const Eigen::MatrixXd T = tangent_basis(g);
      Eigen::VectorXd sum = Eigen::VectorXd::Zero(d - 1), sum2 = Eigen::VectorXd::Zero(d - 1);
      for (int k = 0; k < samples; ++k) {
        const Eigen::VectorXd xi = T.transpose() * sphere_log(g, noisy_bearing(model, k % 7, k, 3, g));
        sum += xi;
        sum2 += xi.cwiseProduct(xi);
      }
      for (int a = 0; a < d - 1; ++a) {
        const double mean = sum(a) / samples;
        const double std = std::sqrt(sum2(a) / samples - mean * mean);
        // The std of a sample std is sigma / sqrt(2 N) = 0.5 %: 4 % is a loose bound.
        EXPECT_NEAR(std / sigma, 1.0, 0.04) << d << " " << sigma;
        EXPECT_LT(std::abs(mean), 5.0 * sigma / std::sqrt(double(samples))) << d << " " << sigma;
      }
    }
  }
}

TEST(Unit, NoiseOrientationAngleHasTheStdAsked) {
  const int samples = 20000;
  std::mt19937_64 rng(706);
  for (int d : {2, 3}) {
    NoiseModel model;
    model.orientation_std_rad = 0.03;
    const Eigen::MatrixXd R = random_rotation(rng, d, M_PI);
    const int k_dim = twist_dimension(d);
    Eigen::VectorXd sum2 = Eigen::VectorXd::Zero(k_dim);
    for (int k = 0; k < samples; ++k) {
      const Eigen::MatrixXd dR = R.transpose() * noisy_rotation(model, 2, k, 1, R);
      Eigen::VectorXd eta(k_dim);
      if (d == 3) {
        eta = so3_log(Eigen::Matrix3d(dR));
      } else {
        eta(0) = so2_log(Eigen::Matrix2d(dR));
      }
      sum2 += eta.cwiseProduct(eta);
    }
    for (int a = 0; a < k_dim; ++a) {
      EXPECT_NEAR(std::sqrt(sum2(a) / samples) / model.orientation_std_rad, 1.0, 0.04) << d;
    }
  }
}

TEST(Unit, NoiseKeyedNormalIsStandardNormal) {
  const int samples = 50000;
  double sum = 0.0, sum2 = 0.0;
  int within_one = 0;
  for (int k = 0; k < samples; ++k) {
    const double x = keyed_normal(11, k % 13, k, k % 5, 0);
    sum += x;
    sum2 += x * x;
    within_one += std::abs(x) < 1.0;
  }
  EXPECT_LT(std::abs(sum / samples), 5.0 / std::sqrt(double(samples)));
  EXPECT_NEAR(sum2 / samples, 1.0, 0.03);
  EXPECT_NEAR(double(within_one) / samples, 0.6827, 0.01);  // P(|x| < 1) of N(0, 1)
}

TEST(Unit, NoiseKeyedDrawsHaveTheirKnownValues) {
  // Known answers, so that a change of the generator (its constants, the order in which a key
  // is mixed, the uniform mapping, Box-Muller, which index a draw takes) cannot pass: every
  // recorded noisy or faulted run depends on these draws. splitmix64: the first three outputs
  // of Vigna's reference splitmix64.c seeded with 0 (its state advances by the constant before
  // mixing, so output n is splitmix64((n - 1) * 0x9e3779b97f4a7c15) here). The rest were
  // computed by an implementation of keyed_random.h's and noise.cpp's definitions in Python
  // (integers exact, the double operations in the same order).
  EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(splitmix64(0x9e3779b97f4a7c15ULL), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(splitmix64(0x3c6ef372fe94f82aULL), 0x06c45d188009454fULL);
  EXPECT_EQ(keyed_bits({1, 0, 0, 0, 0}), 0x348c3d1af8bec8e5ULL);
  EXPECT_EQ(keyed_bits({42, 7, 1000, 2, 16}), 0x031a63e74fb61650ULL);
  // keyed_normal(seed, agent, step, neighbour, index); libm's log and cos may differ in the
  // last bits between C libraries: a few ulps.
  EXPECT_DOUBLE_EQ(keyed_normal(1, 0, 0, 0, 0), 0x1.c58323b56e8fcp+0);
  EXPECT_DOUBLE_EQ(keyed_normal(1, 0, 0, 0, 1), 0x1.242f4154638e6p+1);
  EXPECT_DOUBLE_EQ(keyed_normal(1, 3, 17, 5, 0), 0x1.b4abd775df63cp-1);
  EXPECT_DOUBLE_EQ(keyed_normal(42, 7, 1000, 2, 16), -0x1.20fa4c67b6cd0p+0);
  EXPECT_DOUBLE_EQ(keyed_normal(11, 12, 49999, 4, 0), -0x1.57ad498b5ee7dp-1);
  // A bearing draw takes the indices 0..d-1 of its key, a rotation draw 16 on: agent 2's
  // sensing of neighbour 1 at step 30, seed 5.
  NoiseModel model;
  model.seed = 5;
  model.bearing_std_rad = 0.05;
  const Eigen::VectorXd g = noisy_bearing(model, 2, 30, 1, Eigen::Vector3d(0.6, 0.0, 0.8));
  EXPECT_NEAR(g(0), 0.6158594741098685, 1e-15);
  EXPECT_NEAR(g(1), 0.07331835573550029, 1e-15);
  EXPECT_NEAR(g(2), 0.7844370764193639, 1e-15);
  model.orientation_std_rad = 0.1;
  const Eigen::MatrixXd R = noisy_rotation(model, 2, 30, 1, Eigen::Matrix2d::Identity());
  EXPECT_NEAR(R(1, 0), -0.03928593597310642, 1e-15);  // sin of 0.1 * keyed_normal(5,2,30,1,16)
  EXPECT_NEAR(R(0, 0), 0.999228009632795, 1e-15);
}

TEST(Unit, NoiseKeyedUniformIsStrictlyInsideTheUnitInterval) {
  // The draws behind noise and faults (keyed_random.h): the lowest bit pattern maps to the
  // midpoint of the first of the 2^53 cells, so log(u) is finite; the midpoint of the last
  // one, 1 - 2^-54, is no double and rounds to 1.0, so the range is (0, 1] (the draws of
  // every run depend on this mapping: changing it changes every noisy or faulted run).
  EXPECT_EQ(unit_open(0), 0x1p-54);
  EXPECT_GT(unit_open(0), 0.0);
  EXPECT_EQ(unit_open(~std::uint64_t{0}), 1.0);
  EXPECT_LT(unit_open(~std::uint64_t{0} - (std::uint64_t{1} << 11)), 1.0);
  // A key is mixed part by part: (a) is splitmix64(a), (a, b) is splitmix64(splitmix64(a) ^ b).
  EXPECT_EQ(keyed_bits({7}), splitmix64(7));
  EXPECT_EQ(keyed_bits({7, 9}), splitmix64(splitmix64(7) ^ 9));
  EXPECT_NE(keyed_bits({7, 9}), keyed_bits({9, 7}));
}

}  // namespace
}  // namespace sextant
