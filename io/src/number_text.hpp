#pragma once
// Numbers as text for the CSV writers (private to flatnav_io): printf's %.<P>g without printf's
// locale, format parsing or correctly rounded long arithmetic, which made a third of `flatnav plan`.

namespace flatnav::io {

/// Writes `value` as printf's "%.<digits>g" writes it, for 1 <= digits <= 15, and returns the end.
/// The digits are those of the value scaled by a power of ten in double arithmetic, so the last one
/// may differ by one from printf's correctly rounded digit (a relative 1e-<digits> at most); zero,
/// non-finite values and magnitudes beyond that scaling are written by std::to_chars exactly. `at`
/// has room for 32 characters.
char* write_general(char* at, double value, int digits);

}  // namespace flatnav::io
