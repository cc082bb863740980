#pragma once
// The Boost.Program_options types that model headers name in their add_options / resolve
// declarations, declared without the library's header: the models do not depend on it, only the
// sources that fill the options do.
namespace boost::program_options {
class options_description;
class variables_map;
}  // namespace boost::program_options
