#pragma once
// The run folder: the one place a run writes, holding the files of one run only.
//
// OrthoPD claims a folder by writing a marker file into it (.orthopd-run) and writes only
// into a folder that is new, empty or already claimed; a folder with other files and no
// marker is refused, whatever its name. In a claimed folder it removes only the files it
// writes itself (run_folder_outputs below, their .part files and images/damage-*.png), and
// it removes a link in their place without following it, so nothing outside the folder is
// ever written or removed. A new run clears every output of an earlier run before it
// writes its first file, so after a crash, a kill or a full disk the folder holds files of
// the new run alone, each complete or named .part (or, for fields.h5, marked complete = 0).

#include <string>
#include <vector>

namespace orthopd {

constexpr const char* run_folder_marker = ".orthopd-run";

// Every file a run may leave in its folder (besides images/damage-*.png and the marker).
const std::vector<std::string>& run_folder_outputs();

// Checks an output folder given on the command line: not empty, not the file system's
// root. Throws InputError naming the option.
void check_out_option(const std::string& dir);

// Refuses (InputError) a folder for a new run that is a file, or that holds files but no
// marker; a new folder, an empty one or a claimed one passes. Writes nothing.
void check_new_run_folder(const std::string& dir);

// Makes `dir` the folder of a new run: creates it (and its parents) when absent, refuses a
// folder that holds files but no marker (InputError), writes the marker, removes every
// output of an earlier run and checks the folder can be written (IoError).
void start_run_folder(const std::string& dir);

// Removes `path` when it is a link, never what it points at, so that what is written there
// next stays in the folder; returns whether it was one. IoError when it cannot be removed.
bool remove_link(const std::string& path);

// Checks that `dir` is a claimed run folder, for a run that continues there (InputError).
void check_run_folder(const std::string& dir);

}  // namespace orthopd
