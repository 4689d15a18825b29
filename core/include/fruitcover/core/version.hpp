#pragma once
/// @file
/// The program's version and the commit it was built from (results record both).

namespace fruitcover {

/// The project version, e.g. "0.1.0".
const char* version();

/// The git commit of the build's checkout, with "-modified" when tracked files differed from it,
/// or "unknown" outside a git checkout.
const char* gitCommit();

}  // namespace fruitcover
