# The same C program through pkg-config:
#   make PKG_CONFIG_PATH=<strand prefix>/lib/pkgconfig && ./strand_c_example
# strand-c.pc gives the include folder and the one library, strand_c. BUILD is where the program
# goes (default: this folder); the RPATH lets it run without LD_LIBRARY_PATH.
BUILD ?= .
CC ?= cc
PKG_CONFIG ?= pkg-config
STRAND_CFLAGS := $(shell $(PKG_CONFIG) --cflags strand-c)
STRAND_LIBS := $(shell $(PKG_CONFIG) --libs strand-c)
STRAND_LIBDIR := $(shell $(PKG_CONFIG) --variable=libdir strand-c)

$(BUILD)/strand_c_example: main.c
	@test -n "$(STRAND_LIBDIR)" || { echo "pkg-config finds no strand-c.pc (set PKG_CONFIG_PATH)"; exit 1; }
	$(CC) -std=c99 -Wall -Wextra -Werror $(STRAND_CFLAGS) -o $@ $< $(STRAND_LIBS) -Wl,-rpath,$(STRAND_LIBDIR)

.PHONY: clean
clean:
	rm -f $(BUILD)/strand_c_example
