#pragma once
// Angles: degrees appear only in user-facing parameters and reports, converted here once.
namespace tablegrasp {

constexpr double kPi = 3.14159265358979323846;

constexpr double deg_to_rad(double degrees) { return degrees * (kPi / 180.0); }
constexpr double rad_to_deg(double radians) { return radians * (180.0 / kPi); }

}  // namespace tablegrasp
