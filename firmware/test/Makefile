# Host unit tests of the portable firmware core, and the compile check of the MKR board file
# against the API shim. `make -C firmware/test` builds and runs everything with g++.
CXX ?= g++
ROOT := $(abspath ../..)
BUILD ?= $(ROOT)/firmware/build/host
CORE := $(ROOT)/firmware/loopbook/src/core
WARN := -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror
SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
CXXFLAGS ?= -std=c++11 -O1 -g $(WARN) $(SAN)
TEST_CXXFLAGS := -std=c++17 -O1 -g -Wall -Wextra -Werror $(SAN)

CORE_SRC := $(wildcard $(CORE)/*.cpp)
CORE_OBJ := $(patsubst $(CORE)/%.cpp,$(BUILD)/core/%.o,$(CORE_SRC))
TEST_SRC := $(wildcard *.cpp)
TEST_OBJ := $(patsubst %.cpp,$(BUILD)/test/%.o,$(TEST_SRC))
HDR := $(wildcard $(CORE)/*.h) $(wildcard *.h)

.PHONY: all run mkr clean
all: run mkr

$(BUILD)/core/%.o: $(CORE)/%.cpp $(HDR)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -c $< -o $@

$(BUILD)/test/%.o: %.cpp $(HDR)
	@mkdir -p $(dir $@)
	$(CXX) $(TEST_CXXFLAGS) -c $< -o $@

$(BUILD)/host_tests: $(CORE_OBJ) $(TEST_OBJ)
	$(CXX) $(TEST_CXXFLAGS) $^ -o $@

run: $(BUILD)/host_tests
	$(BUILD)/host_tests $(ROOT)

# The MKR Zero + Motor Carrier board file, compiled as the IDE would (ARDUINO_ARCH_SAMD) against
# the shim in firmware/shim/, linked with the core and run through a short smoke test.
SHIM := $(ROOT)/firmware/shim
$(BUILD)/mkr_smoke: $(ROOT)/firmware/loopbook/board_mkr.cpp $(SHIM)/shim.cpp $(SHIM)/mkr_smoke.cpp $(CORE_SRC) $(HDR) $(wildcard $(SHIM)/*.h)
	@mkdir -p $(dir $@)
	$(CXX) -std=c++11 -O1 -g $(WARN) $(SAN) -DARDUINO_ARCH_SAMD -DARDUINO_SAMD_MKRZERO -DARDUINO=10819 \
	  -I$(SHIM) -I$(ROOT)/firmware/loopbook \
	  $(ROOT)/firmware/loopbook/board_mkr.cpp $(SHIM)/shim.cpp $(SHIM)/mkr_smoke.cpp $(CORE_SRC) -o $@

mkr: $(BUILD)/mkr_smoke
	$(BUILD)/mkr_smoke

clean:
	rm -rf $(BUILD)
