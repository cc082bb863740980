// One process's domain (domain.hpp), and the choice of domain.
#include "filmdem/dem/domain.hpp"

#include "column_domain.hpp"
#include "filmdem/dem/engine_data.hpp"

namespace filmdem::dem {

// Declared here only (ColumnDomain: column_domain.hpp).
class SerialDomain final : public Domain {
 public:
  explicit SerialDomain(const EngineData& data) : d_(data) {}
  bool is_root() const override { return true; }
  bool distributed() const override { return false; }
  double max(double x) const override { return x; }
  void sum(std::vector<double>&) const override {}
  // Engine order is film order here: the sums run through the terms as they come.
  std::vector<double> sums_in_film_order(const std::vector<double>& terms,
                                         int width) const override {
    const auto w = static_cast<std::size_t>(width);
    std::vector<double> s(w, 0.0);
    for (std::size_t t = 0; t + w <= terms.size(); t += w)
      for (std::size_t c = 0; c < w; ++c) s[c] += terms[t + c];
    return s;
  }
  void before_build() override {}
  const std::uint8_t* searched() const override { return nullptr; }
  const ThreadBlocks& search_blocks() const override { return d_.chunks; }
  void balance_search_blocks(int) override {}
  void after_build() override {}
  void refresh_ghosts() override {}
  void exchange_forces() override {}
  void gather_to_root(bool) override {}
  std::vector<double> contact_history_rows() const override { return d_.contact_rows(); }
  const ParticleStore* gathered() const override { return nullptr; }
  const std::vector<SinterBridge>* gathered_bridges() const override { return nullptr; }
  void set_rebalance_threshold(double, bool) override {}
  std::string report() const override { return {}; }

 private:
  const EngineData& d_;
};

std::unique_ptr<Domain> make_domain(EngineData& data, Motion& motion,
                                    std::shared_ptr<Communicator> comm) {
  if (comm && comm->size() > 1)
    return std::make_unique<ColumnDomain>(data, motion, std::move(comm));
  return std::make_unique<SerialDomain>(data);
}

}  // namespace filmdem::dem
