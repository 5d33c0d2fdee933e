// The record of a stage of `regard run` ("<stage>.key" beside its outputs), which decides whether
// the stage can be skipped. Its first line is the key of the stage's inputs; every further line is
// one output file, "<16 hex digits of XXH3> <path relative to the record's folder>". A stage is
// unchanged only if its record holds the stage's key, every file it lists is there with the hash it
// recorded, and every output the stage needs is listed: an output deleted, cut or overwritten by
// another process (two runs on one folder, a hand edit) makes the stage run again.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "regard/core/status.h"

namespace regard::studies::internal {

// Every regular file under `dir` (recursively), sorted; none where `dir` does not exist.
std::vector<std::filesystem::path> FilesUnder(const std::filesystem::path& dir);

// Writes `record` (atomically): `key`, then each file of `outputs` (a folder stands for every file
// under it) with its hash, relative to `dir`.
Status WriteStageRecord(const std::filesystem::path& record, const std::string& key,
                        const std::filesystem::path& dir, const std::vector<std::filesystem::path>& outputs);

// Whether the stage that wrote `record` is unchanged (above). `required`: outputs that must exist
// and, if files, be listed (a folder must exist; the files listed under it are checked).
bool StageUnchanged(const std::filesystem::path& record, const std::string& key, const std::filesystem::path& dir,
                    const std::vector<std::filesystem::path>& required);

}  // namespace regard::studies::internal
