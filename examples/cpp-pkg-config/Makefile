# A program that uses an installed Strand through pkg-config:
#   make PKG_CONFIG_PATH=<strand prefix>/lib/pkgconfig && ./version_check
# BUILD is where the program goes (default: this folder). The RPATH points at
# Strand's libdir so that the program runs without LD_LIBRARY_PATH.
BUILD ?= .
CXX ?= c++
PKG_CONFIG ?= pkg-config
STRAND_CFLAGS := $(shell $(PKG_CONFIG) --cflags strand)
STRAND_LIBS := $(shell $(PKG_CONFIG) --libs strand)
STRAND_LIBDIR := $(shell $(PKG_CONFIG) --variable=libdir strand)

$(BUILD)/version_check: main.cpp
	@test -n "$(STRAND_LIBS)" || { echo "pkg-config finds no strand.pc (set PKG_CONFIG_PATH)"; exit 1; }
	$(CXX) -std=c++20 -Wall -Wextra -Werror $(STRAND_CFLAGS) -o $@ $< $(STRAND_LIBS) -Wl,-rpath,$(STRAND_LIBDIR)

.PHONY: clean
clean:
	rm -f $(BUILD)/version_check
