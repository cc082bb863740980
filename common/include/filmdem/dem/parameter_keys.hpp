#pragma once
// The option keys a model's parameter struct declares, each `section.key` in a scene's INI file or
// on the command line, next to the struct it fills (the term's header). The scene implements it
// over Boost.Program_options, so the headers do not include the library; each key's default is
// the field's value when it is declared.
namespace filmdem::dem {

class ParameterKeys {
 public:
  virtual void add(const char* key, double& value, const char* help) = 0;
  virtual void add(const char* key, int& value, const char* help) = 0;
  virtual void add(const char* key, bool& value, const char* help) = 0;

 protected:
  ~ParameterKeys() = default;
};

}  // namespace filmdem::dem
