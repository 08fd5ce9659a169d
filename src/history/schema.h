// The history's schema as a list of migrations (internal): step i brings a database from
// version i to i + 1 (version 0: empty). docs/history.md documents every table and column.
#pragma once

#include <string>
#include <vector>

namespace catenary::history::schema {

// 'CATH' in PRAGMA application_id: the file is a catenaryd trip history.
inline constexpr int kApplicationId = 0x43415448;

const std::vector<std::string>& migrations();

}  // namespace catenary::history::schema
