#pragma once
// strut-fw --config FILE: FirmwareConfig from a file of "key = value" lines (keys as in
// config_fields.hpp, '#' starts a comment line); keys the file leaves out keep their defaults.
// A tiny reader here rather than nlohmann-json: the board process is built like the firmware
// (no exceptions, no RTTI, no heap after setup) and carries no host library; the format is the
// simulator's --set key=value, one per line.
#include <cstdio>

#include "firmware/config.hpp"

namespace sb::fw::app {

// Reads path over config. Every bad line (unknown key, no '=', a value that does not parse or is
// out of range, a key given twice) and every failed check between fields is one line on log,
// "strut-fw: FILE:LINE: ..."; returns how many (0: accepted). A bad line changes nothing.
int read_config_file(const char* path, FirmwareConfig& config, std::FILE* log);

// Every field in its range, and the checks between fields; one line per bad field on log
// ("strut-fw: SOURCE: ..."). Returns how many.
int check_config(const FirmwareConfig& config, const char* source, std::FILE* log);

// Every field as "key = value", in a form read_config_file reads back to the same config.
void write_config(const FirmwareConfig& config, std::FILE* out);

}  // namespace sb::fw::app
