#pragma once
// What lies between a muscle's motor drive and its cable: the spool the cable winds on, the
// gearhead and the motor's encoder and torque constant. A CiA 402 drive speaks encoder counts and
// motor current; the board turns them into rest length and tension with these. The firmware's
// FirmwareConfig::drive and the virtual CiA 402 drives (sim_hal/canopen) both default to them.
//
// The spool is the design brief's (300 N stall = 3 N·m on a 1 cm spool); the rest is a typical
// brushless servo with a planetary gearhead: 0.3 m/s of cable is 10,000 rpm at the motor, the
// 300 N stall 3.4 A, both within such a motor's ratings.
namespace sb::hal {

inline constexpr double kSpoolRadius_m = 0.01;
inline constexpr double kGearRatio = 35.0;  // motor turns per spool turn
inline constexpr double kEncoderCountsPerMotorRev = 4096.0;
inline constexpr double kTorqueConstant_NmPerA = 0.0255;  // at the motor shaft
inline constexpr double kMotorRatedCurrent_A = 4.0;       // what 0x6078's per mille refer to

}  // namespace sb::hal
