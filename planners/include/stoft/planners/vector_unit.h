#pragma once
// Which vector unit runs the planner's passes over the samples (the sampled penalties and the
// dense check): the compiler's baseline x86-64 target (SSE2) or AVX2. The two give bit-identical
// plans, so the choice changes only the speed; `automatic` takes the best the CPU has.

#include <optional>
#include <string_view>

namespace stoft::planners {

enum class VectorUnit { automatic, baseline, avx2 };

std::string_view to_string(VectorUnit unit);
// The unit by its name ("automatic", "baseline", "avx2"); nullopt for any other.
std::optional<VectorUnit> parse_vector_unit(std::string_view name);
// Whether this CPU and build can run `unit` (automatic and baseline always can).
bool vector_unit_available(VectorUnit unit);
// The unit that `unit` runs on here: automatic becomes avx2 where available, else baseline.
VectorUnit resolve(VectorUnit unit);

}  // namespace stoft::planners
