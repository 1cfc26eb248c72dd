// SPDX-License-Identifier: MIT
// The table of contact laws: the config keyword of each, in order of precedence (a pair of species
// with different laws takes the one listed first). Adding a law: one row here, its enumerator in
// contact_law.hpp, its parameters in make_contact_scale and its evaluator in contact_laws.hpp
// (docs/extending.md#a-contact-law).
#include "dem_micro/contact/contact_law.hpp"

#include <array>
#include <stdexcept>

namespace admix::dem {
namespace {

struct LawEntry {
  ContactLawKind kind;
  const char* name;
};

constexpr std::array<LawEntry, kContactLawCount> kLaws{{
    {ContactLawKind::Jkr, "jkr"},
    {ContactLawKind::Dmt, "dmt"},
    {ContactLawKind::HertzMindlin, "hertz_mindlin"},
    {ContactLawKind::LinearSpringDashpot, "linear"},
}};

std::size_t rank(ContactLawKind k) {
  for (std::size_t r = 0; r < kLaws.size(); ++r)
    if (kLaws[r].kind == k) return r;
  throw std::invalid_argument("contact law: unknown kind " + std::to_string(static_cast<int>(k)));
}

}  // namespace

const char* contact_law_name(ContactLawKind k) { return kLaws[rank(k)].name; }

ContactLawKind contact_law_from_name(const std::string& name) {
  for (const LawEntry& e : kLaws)
    if (name == e.name) return e.kind;
  std::string list;
  for (const LawEntry& e : kLaws) list += std::string(list.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument("contact law '" + name + "' is not one of " + list);
}

std::vector<std::string> contact_law_names() {
  std::vector<std::string> out;
  for (const LawEntry& e : kLaws) out.emplace_back(e.name);
  return out;
}

ContactLawKind pair_contact_law(ContactLawKind a, ContactLawKind b) { return rank(a) <= rank(b) ? a : b; }

}  // namespace admix::dem
