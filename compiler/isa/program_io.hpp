#pragma once
// The program file (`.snp`, docs/isa.md "Program file"): writer, reader and the validation
// that every backend relies on. A Program that passed `validate_program` (or came out of
// `parse_program`) can be executed without further range checks.
#include "compiler/isa/program.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace spikenerf::isa {

constexpr char kMagic[4] = {'S', 'N', 'P', 'U'};
// The writer emits version 1 for a program without windows (byte-identical to before),
// version 2 when the code uses WIN or a LAYER loop order and version 3 when a layer has signed
// spikes (LayerDesc::sgn); the reader accepts all three.
constexpr uint32_t kVersionSigned = 3;
constexpr uint32_t kVersion = 2;
constexpr uint32_t kVersionNoWindows = 1;
constexpr uint32_t kDescSignedBit = 1u << 8;  // LAYERS word 0: kind | sgn << 8
constexpr size_t kHeaderBytes = 24;
constexpr size_t kSectionHeaderBytes = 16;
constexpr size_t kDescWords = 16;

enum class Section : uint32_t { CODE = 1, LAYERS = 2, WEIGHTS = 3, BIASES = 4, CONSTS = 5, META = 6 };
std::string to_string(Section s);

uint32_t crc32(std::string_view bytes);  // IEEE 802.3, reflected, init/xorout 0xFFFFFFFF

// Canonical bytes: per network CODE, LAYERS, WEIGHTS, BIASES, CONSTS, then META (net 0);
// META is nlohmann's compact dump (sorted keys). Validates first (tests that build malformed
// files pass validate = false).
std::string serialize_program(const Program& p, bool validate = true);
void save_program(const std::string& path, const Program& p);  // atomic

// Parse and validate. `name` prefixes every error ("name: offset N (...): what").
Program parse_program(std::string_view bytes, const std::string& name,
                      std::optional<uint64_t> expected_arch_hash = std::nullopt);
Program load_program(const std::string& path, std::optional<uint64_t> expected_arch_hash = std::nullopt);

// Semantic checks of docs/isa.md on an in-memory program. `locate(section, net, element)`
// names the place of an error (the parser passes file offsets); the default names fields.
using Locator = std::function<std::string(Section, size_t net, size_t element)>;
void validate_program(const Program& p, const std::string& where, const Locator& locate = nullptr);

}  // namespace spikenerf::isa
