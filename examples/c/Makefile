# The same C program through pkg-config:
#   make PKG_CONFIG_PATH=<strand prefix>/lib/pkgconfig && ./strand_c_example
# strand.pc gives the include and library folders; a C program links the one
# library strand_c. BUILD is where the program
# goes (default: this folder); the RPATH lets it run without LD_LIBRARY_PATH.
BUILD ?= .
CC ?= cc
PKG_CONFIG ?= pkg-config
STRAND_CFLAGS := $(shell $(PKG_CONFIG) --cflags strand)
STRAND_LIBDIR := $(shell $(PKG_CONFIG) --variable=libdir strand)

$(BUILD)/strand_c_example: main.c
	@test -n "$(STRAND_LIBDIR)" || { echo "pkg-config finds no strand.pc (set PKG_CONFIG_PATH)"; exit 1; }
	$(CC) -std=c99 -Wall -Wextra -Werror $(STRAND_CFLAGS) -o $@ $< -L$(STRAND_LIBDIR) -lstrand_c -Wl,-rpath,$(STRAND_LIBDIR)

.PHONY: clean
clean:
	rm -f $(BUILD)/strand_c_example
