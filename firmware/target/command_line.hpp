// The semihosting command line of the emulation images (firmware/target/*_main.cpp), split into
// words in place: no heap, no strtok state.
#pragma once

#include <cstddef>

namespace busrange::target {

// Splits `line` at blanks (written over with NULs) into at most `max` words. Returns their count.
inline int split_words(char* line, const char** words, int max) {
  int n = 0;
  for (char* p = line; *p != '\0' && n < max;) {
    while (*p == ' ') *p++ = '\0';
    if (*p == '\0') break;
    words[n++] = p;
    while (*p != '\0' && *p != ' ') ++p;
  }
  return n;
}

inline bool same_text(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) ++a, ++b;
  return *a == *b;
}

}  // namespace busrange::target
