# calstand_common: the error types every layer shares (header-only) and the few helpers that
# both standd and standctl need: the token file reader and terminal-safe text.
calstand_library(calstand_common)
