#pragma once
// The minimum-crackle QP's constant tables, compiled into the library as constant data (the build
// generates their source with tools/generate_qp_tables.cpp): a solve, a chain or a plan never
// builds a table, not even the first one in a process.

#include "qp_table_builder.hpp"

namespace flatnav::qp_tables {

extern const Tables kTables;

}  // namespace flatnav::qp_tables
