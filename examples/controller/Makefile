# The example controllers built with pkg-config against an installed ctab:
#   make PKG_CONFIG_PATH=PREFIX/lib/pkgconfig           # libctab.so
#   make PKG_CONFIG_PATH=PREFIX/lib/pkgconfig STATIC=1  # libctab.a
# Static: `pkg-config --static` adds what libctab.a needs (libstdc++, libm);
# -Bstatic around -lctab makes the linker take libctab.a although
# libctab.so lies next to it.
PKG_CONFIG ?= pkg-config
CC ?= cc
CXX ?= c++
CFLAGS ?= -O2
CXXFLAGS ?= -O2
comma := ,

CTAB_CFLAGS := $(shell $(PKG_CONFIG) --cflags ctab)
ifeq ($(STATIC),1)
CTAB_LIBS := $(patsubst -lctab,-Wl$(comma)-Bstatic -lctab -Wl$(comma)-Bdynamic,\
               $(shell $(PKG_CONFIG) --static --libs ctab))
else
CTAB_LIBS := $(shell $(PKG_CONFIG) --libs ctab)
endif

all: controller-c controller-cpp

controller-c: main.c
	$(CC) -std=c99 $(CFLAGS) $(CTAB_CFLAGS) -o $@ $< $(LDFLAGS) $(CTAB_LIBS)

controller-cpp: main.cpp
	$(CXX) -std=c++20 $(CXXFLAGS) $(CTAB_CFLAGS) -o $@ $< $(LDFLAGS) $(CTAB_LIBS)

clean:
	rm -f controller-c controller-cpp

.PHONY: all clean
