# Builds the walton / walton_coulomb contact-model plugin against the Debian
# LIGGGHTS 3.8 headers (libliggghts-dev) into ../build/libwalton_contact.so.
LIGGGHTS_INC ?= /usr/include/liggghts
BUILD        ?= ../build
CXX          ?= g++
MPI_CFLAGS   := $(shell mpicxx --showme:compile 2>/dev/null || pkg-config --cflags ompi-cxx 2>/dev/null)
VERSION      := $(shell cat VERSION)
# hidden visibility: the plugin's copies of LIGGGHTS inline templates must not
# interpose on the library's own (built-in models would run our instances)
CXXFLAGS     ?= -O3 -march=x86-64-v2 -g
CXXFLAGS     += -std=c++11 -fPIC -fvisibility=hidden -fvisibility-inlines-hidden \
                -Wall -Wno-unused-variable -Wno-unused-but-set-variable -Wno-unused-function -Wno-class-memaccess \
                -DLAMMPS_GZIP -DOMPI_SKIP_MPICXX -DMPICH_SKIP_MPICXX -DWALTON_PLUGIN_VERSION='"$(VERSION)"'
HEADERS      := normal_model_walton.h tangential_model_walton_coulomb.h walton_properties.h

all: $(BUILD)/libwalton_contact.so

$(BUILD)/include/style_normal_model.h: gen_style_headers.sh $(HEADERS)
	./gen_style_headers.sh $(LIGGGHTS_INC) . $(BUILD)/include

$(BUILD)/libwalton_contact.so: walton_plugin.cpp $(HEADERS) VERSION $(BUILD)/include/style_normal_model.h
	$(CXX) $(CXXFLAGS) $(MPI_CFLAGS) -I. -I$(BUILD)/include -I$(LIGGGHTS_INC) \
	    -shared -o $@.tmp walton_plugin.cpp -lliggghts
	mv $@.tmp $@

clean:
	rm -rf $(BUILD)/include $(BUILD)/libwalton_contact.so

.PHONY: all clean
