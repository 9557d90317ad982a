// The one spelling of every enumerated value pdsgen reads or writes: option values, provenance
// fields and messages all come from these tables (formats.cpp, provenance.cpp and both command
// lines).
#pragma once

#include <string_view>

#include "pdsgen/io/formats.h"
#include "pdsgen/sampler.h"

namespace pdsgen::io {

template <typename Enum>
struct Named {
  const char* name;
  Enum value;
};

inline constexpr Named<Format> kFormatNames[] = {
    {"csv", Format::csv}, {"txt", Format::txt}, {"json", Format::json}, {"ply", Format::ply},
    {"npy", Format::npy}, {"exr", Format::exr}, {"png", Format::png},   {"tiff", Format::tiff}};
inline constexpr Named<SampleType> kSampleTypeNames[] = {{"uint8", SampleType::uint8},
                                                         {"uint16", SampleType::uint16},
                                                         {"half", SampleType::half},
                                                         {"float", SampleType::float32},
                                                         {"double", SampleType::float64}};
// The first is the default; a new mask kind is one more entry here (and its Mask value).
inline constexpr Named<Mask> kMaskNames[] = {{"dots", Mask::dots},
                                             {"distance", Mask::distance},
                                             {"cells", Mask::cells},
                                             {"threshold", Mask::threshold}};
inline constexpr Named<VolumeLayout> kLayoutNames[] = {{"slices", VolumeLayout::slices},
                                                       {"atlas", VolumeLayout::atlas}};
inline constexpr Named<Boundary> kBoundaryNames[] = {{"periodic", Boundary::periodic},
                                                     {"bounded", Boundary::bounded}};
inline constexpr Named<StopRule> kStopRuleNames[] = {
    {"saturation", StopRule::saturation}, {"time", StopRule::time}, {"count", StopRule::count}};
inline constexpr Named<ConflictRule> kConflictNames[] = {{"max", ConflictRule::max},
                                                         {"sum", ConflictRule::sum}};
inline constexpr Named<SpacingKind> kSpacingKindNames[] = {{"density", SpacingKind::density},
                                                           {"radius_map", SpacingKind::radius}};

// The name of `value` in `table`; "?" for a value the table lacks.
template <typename Enum, std::size_t N>
constexpr std::string_view name_in(const Named<Enum> (&table)[N], Enum value) {
  for (const Named<Enum>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  return "?";
}

}  // namespace pdsgen::io
