#pragma once
// A validator for the subset of JSON Schema 2020-12 that
// protocol/schema/obscura-protocol.schema.json uses (Debian 12 packages no
// C++ JSON Schema validator). Test-only: it checks that what the encoders
// emit is what the normative schema allows. Strict mode treats an object
// schema without "additionalProperties" as closed, so an encoder field the
// schema does not document fails the test.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace obscura::protocol::test {

class SchemaSubsetValidator {
  public:
    explicit SchemaSubsetValidator(nlohmann::json root, bool strict = true)
        : mRoot(std::move(root)), mStrict(strict) {}

    // Errors as "path: reason"; empty when valid. Unsupported keywords are
    // reported too, so the schema cannot silently outgrow the validator.
    std::vector<std::string> validate(const nlohmann::json& instance,
                                      const nlohmann::json& schema) const;
    std::vector<std::string> validate(const nlohmann::json& instance) const {
        return validate(instance, mRoot);
    }
    const nlohmann::json& resolve(const std::string& ref) const;

  private:
    void check(const nlohmann::json& instance, const nlohmann::json& schema,
               const std::string& path, std::vector<std::string>& errors) const;

    nlohmann::json mRoot;
    bool mStrict;
};

}  // namespace obscura::protocol::test
