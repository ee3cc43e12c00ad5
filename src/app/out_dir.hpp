// The --out folder of a command that writes many files (sim, run --headless).
//
// Created when missing. One that already holds anything is refused, so two
// runs never mix their files silently, unless `overwrite` (--overwrite): then
// the files this command writes (`owns` says which names, by their shape:
// particles_NNNNNN.csv ...), and temporary files a killed run left, are
// removed first and anything else is left alone.
#pragma once

#include <functional>
#include <string>

namespace arfluid::app {

// `prefix` + six or more digits + `suffix`, e.g. ("particles_", ".csv").
bool numbered_name(const std::string& name, const char* prefix, const char* suffix);

// Throws InputError naming the folder (and --overwrite) when it cannot be used.
// Returns how many files of an earlier run were removed.
// `option` names the folder's option in the messages.
int prepare_out_dir(const std::string& dir, bool overwrite, const std::function<bool(const std::string&)>& owns,
                    const std::string& option = "--out");

}  // namespace arfluid::app
