// Endcap contact sensors: the threshold on the mean normal force, the 12-bit word, and the
// seeded noise and dropout.
#include <gtest/gtest.h>

#include <vector>

#include "firmware/topology/faces.hpp"
#include "sim_hal/sensing/contact_sensors.hpp"
#include "sim_hal/virtual_robot.hpp"
#include "tests/sim/ideal_sensors.hpp"

namespace sb::sim {
namespace {

// The defaults have noise, flips, dropout and a period of latency; each test adds back only the
// imperfection it measures.
using test::ideal_sensors;

TEST(SimContactSensors, ThresholdAppliesToTheMeanOverThePeriod) {
  SimConfig config = ideal_sensors();
  config.contact.sensor_threshold_N = 5.0;
  ContactSensors sensors(config, 1);
  for (int step = 0; step < 10; ++step) {
    if (step == 0) sensors.add_force(3, 40.0, 0.031);  // a 1-step 40 N spike: mean 4 N
    sensors.add_force(4, 6.0, 0.031);                  // a steady 6 N
    sensors.end_physics_step();
  }
  sensors.sample(10000);
  EXPECT_DOUBLE_EQ(sensors.mean_force_N(3), 4.0);
  EXPECT_DOUBLE_EQ(sensors.mean_force_N(4), 6.0);
  EXPECT_FALSE(sensors.reading(3).in_contact);
  EXPECT_TRUE(sensors.reading(4).in_contact);
  EXPECT_TRUE(sensors.reading(4).valid);
  EXPECT_EQ(sensors.reading(4).stamp_us, 10000u);
  EXPECT_EQ(sensors.bits(), 1u << 4);
  // A new period starts from zero.
  sensors.end_physics_step();
  sensors.sample(20000);
  EXPECT_EQ(sensors.bits(), 0u);
}

TEST(SimContactSensors, NoReadingBeforeTheFirstSample) {
  VirtualRobot robot(SimConfig{}, 1);
  for (int n = 0; n < topo::kNodes; ++n) EXPECT_FALSE(robot.contact_reading(n).valid);
  EXPECT_EQ(robot.contact_bits(), 0u);
}

SimConfig settled_config() {
  SimConfig config = ideal_sensors();
  config.start.face_down = 4;
  return config;
}

TEST(SimContactSensors, FullDropoutInvalidatesEverything) {
  SimConfig config = settled_config();
  config.contact.dropout_probability = 1.0;
  VirtualRobot robot(config, 1);
  robot.settle(30.0);
  for (int n = 0; n < topo::kNodes; ++n) EXPECT_FALSE(robot.contact_reading(n).valid);
  EXPECT_EQ(robot.contact_bits(), 0u);
}

TEST(SimContactSensors, CertainFlipInvertsEveryBit) {
  SimConfig config = settled_config();
  config.contact.noise_flip_probability = 1.0;
  VirtualRobot robot(config, 1);
  ASSERT_TRUE(robot.settle(30.0));
  EXPECT_EQ(robot.contact_bits(), 0xFFFu & ~topo::face_node_mask(4));
}

TEST(SimContactSensors, NoiseAndDropoutHappenAtTheirRates) {
  SimConfig config = settled_config();
  config.contact.noise_flip_probability = 0.1;
  config.contact.dropout_probability = 0.05;
  VirtualRobot robot(config, 99);
  ASSERT_TRUE(robot.settle(30.0));
  const unsigned truth = topo::face_node_mask(4);
  int flips = 0;
  int drops = 0;
  int readings = 0;
  for (int k = 0; k < 2000; ++k) {
    robot.step_control_period();
    for (int n = 0; n < topo::kNodes; ++n) {
      const hal::ContactReading r = robot.contact_reading(n);
      ++readings;
      if (!r.valid) {
        ++drops;
      } else if (r.in_contact != (((truth >> n) & 1u) != 0)) {
        ++flips;
      }
    }
  }
  // 24000 readings: the 3-sigma bands are about ±0.6 % and ±0.4 %.
  EXPECT_NEAR(static_cast<double>(drops) / readings, 0.05, 0.006);
  EXPECT_NEAR(static_cast<double>(flips) / (readings - drops), 0.1, 0.008);
}

TEST(SimContactSensors, ForceNoiseMakesFalseContactsAtTheGaussianRate) {
  // Endcaps off the ground carry 0 N; with σ = threshold a reading is above it with
  // probability P(Z > 1) = 0.1587. Endcaps on the ground (~59 N) stay in contact.
  SimConfig config = settled_config();
  config.contact.force_noise_N = config.contact.sensor_threshold_N;
  VirtualRobot robot(config, 5);
  ASSERT_TRUE(robot.settle(30.0));
  const unsigned truth = topo::face_node_mask(4);
  int false_contacts = 0;
  int lost_contacts = 0;
  int air_readings = 0;
  for (int k = 0; k < 2000; ++k) {
    robot.step_control_period();
    for (int n = 0; n < topo::kNodes; ++n) {
      const bool down = ((truth >> n) & 1u) != 0;
      const bool reads = robot.contact_reading(n).in_contact;
      if (down) {
        lost_contacts += reads ? 0 : 1;
      } else {
        ++air_readings;
        false_contacts += reads ? 1 : 0;
      }
    }
  }
  // 18000 readings in the air: 3 sigma is about ±0.8 %.
  EXPECT_NEAR(static_cast<double>(false_contacts) / air_readings, 0.1587, 0.008);
  EXPECT_EQ(lost_contacts, 0);
}

TEST(SimContactSensors, LatencyDelaysEveryReadingByWholePeriods) {
  // Sensors do not act on the physics, so a robot with latency sees what one without it saw
  // latency periods earlier, through the drop and landing.
  SimConfig prompt_config = settled_config();
  SimConfig late_config = prompt_config;
  late_config.contact.latency_s = 0.03;
  VirtualRobot prompt(prompt_config, 3);
  VirtualRobot late(late_config, 3);
  std::vector<std::uint16_t> seen;
  int changes = 0;
  for (int k = 0; k < 300; ++k) {
    prompt.step_control_period();
    late.step_control_period();
    if (!seen.empty() && prompt.contact_bits() != seen.back()) ++changes;
    seen.push_back(prompt.contact_bits());
    if (k < 3) {
      for (int n = 0; n < topo::kNodes; ++n) EXPECT_FALSE(late.contact_reading(n).valid);
    } else {
      ASSERT_EQ(late.contact_bits(), seen[k - 3]) << "period " << k;
      EXPECT_EQ(late.contact_reading(0).stamp_us, prompt.contact_reading(0).stamp_us);
    }
  }
  EXPECT_GT(changes, 0);  // the landing is in the window
}

TEST(SimContactSensors, EndcapSphereOnlyIgnoresShaftContacts) {
  SimConfig config = ideal_sensors();
  config.contact.endcap_sphere_only = true;
  config.contact.sensor_threshold_N = 5.0;
  ContactSensors sensors(config, 1);
  for (int step = 0; step < 10; ++step) {
    sensors.add_force(2, 50.0, config.rod.radius_m);         // on the sphere
    sensors.add_force(3, 50.0, config.rod.radius_m + 0.05);  // on the shaft, 5 cm in
    sensors.end_physics_step();
  }
  sensors.sample(10000);
  EXPECT_EQ(sensors.bits(), 1u << 2);
  // Off, the shaft's touch counts for the nearer endcap.
  config.contact.endcap_sphere_only = false;
  ContactSensors whole_rod(config, 1);
  whole_rod.add_force(3, 50.0, config.rod.radius_m + 0.05);
  whole_rod.end_physics_step();
  whole_rod.sample(10000);
  EXPECT_EQ(whole_rod.bits(), 1u << 3);
}

TEST(SimContactSensors, HighThresholdSeesNoContact) {
  SimConfig config = settled_config();
  config.contact.sensor_threshold_N = 1000.0;
  VirtualRobot robot(config, 1);
  ASSERT_TRUE(robot.settle(30.0));
  EXPECT_EQ(robot.contact_bits(), 0u);
  for (int n = 0; n < topo::kNodes; ++n) EXPECT_TRUE(robot.contact_reading(n).valid);
}

}  // namespace
}  // namespace sb::sim
