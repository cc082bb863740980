// Foundation: units, counter-based RNG, film file round trip and validation.
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "check.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film.hpp"
#include "filmdem/h5.hpp"
#include "filmdem/rng.hpp"
#include "filmdem/units.hpp"

using namespace filmdem;

TEST(units_parse_lengths_and_composites) {
  CHECK_NEAR(units::to_si("m"), 1.0, 0);
  CHECK_REL(units::to_si("nm"), 1e-9, 1e-15);
  CHECK_REL(units::to_si("Angstrom"), 1e-10, 1e-15);
  CHECK_REL(units::to_si("A"), 1e-10, 1e-15);
  CHECK_REL(units::to_si("um"), 1e-6, 1e-15);
  CHECK_REL(units::to_si("nm ps-1"), 1e3, 1e-12);
  CHECK_REL(units::to_si("Angstrom fs-1"), 1e5, 1e-12);
  CHECK_REL(units::to_si("kg"), 1.0, 1e-15);
  CHECK_REL(units::to_si("MPa"), 1e6, 1e-15);
  CHECK(units::dimension("m s-1") == (units::Dimension{1, 0, -1}));
  CHECK(units::dimension("N m") == (units::Dimension{2, 1, -2}));
  CHECK_THROWS(units::to_si("furlong"), std::invalid_argument);
}

TEST(philox_known_answer) {
  // Random123 known-answer vector for philox4x32-10: counter 0, key 0.
  CounterRng rng(0, 0, 0);
  CHECK(rng.next_u32() == 0x6627e8d5u);
  CHECK(rng.next_u32() == 0xe169c58du);
  CHECK(rng.next_u32() == 0xbc57ac4cu);
  CHECK(rng.next_u32() == 0x9b00dbd8u);
}

TEST(rng_streams_are_independent_of_order_and_seekable) {
  CounterRng a(42, 3, 1000), b(42, 3, 1000), c(42, 3, 1001);
  double sum = 0;
  for (int i = 0; i < 10; ++i) {
    const double x = a.uniform();
    CHECK(x > 0 && x < 1);
    CHECK(x == b.uniform());
    sum += std::fabs(x - c.uniform());
  }
  CHECK(sum > 0);
  CounterRng d(42, 3, 1000);
  for (int i = 0; i < 7; ++i) d.next_u32();
  CounterRng e(42, 3, 1000);
  e.seek(d.position());
  CHECK(d.next_u32() == e.next_u32());
  // Mean and variance of uniforms, and the mean of normals, within 5 standard errors.
  CounterRng f(7, 0, 0);
  double m = 0, m2 = 0, nm = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = f.uniform();
    m += u;
    m2 += u * u;
    nm += f.normal();
  }
  m /= n;
  m2 /= n;
  CHECK_NEAR(m, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  CHECK_NEAR(m2 - m * m, 1.0 / 12, 5e-3 / 12);
  CHECK_NEAR(nm / n, 0.0, 5 / std::sqrt(n));
}

namespace {
Film sample_film() {
  Film f;
  f.box.edges = Vec3(100e-9, 80e-9, 60e-9);
  f.box.periodic = {true, true, false};
  f.step = 1234;
  f.time = 6.17e-10;
  for (int i = 0; i < 5; ++i) {
    f.position.emplace_back(10e-9 * i + 1e-9, 5e-9 * i, 20e-9 + i * 1e-9);
    f.radius.push_back(4.5e-9 + 0.1e-9 * i);
    f.aggregate.push_back(i / 3);
    f.id.push_back(100 + i);
    f.velocity.emplace_back(0.1 * i, -0.2, 0.3);
    f.angular_velocity.emplace_back(1e6, 2e6 * i, -3e6);
    f.orientation.push_back({1.0, 0.0, 0.0, 0.0});
  }
  SinterBridge b;
  b.i = 0;
  b.j = 1;
  b.rest_length = 9.1e-9;
  b.bridge_radius = 2.16e-9;
  b.normal_force = Vec3(1e-9, 2e-9, 3e-9);
  b.shear_force = Vec3(-1e-10, 0, 4e-10);
  b.twist_moment = Vec3(1e-18, 0, 0);
  b.bend_moment = Vec3(0, 2e-18, 0);
  f.bridges.push_back(b);
  b.i = 3;
  b.j = 4;
  b.status = BridgeStatus::broken_tangential;
  b.break_time = 1e-9;
  b.break_position = Vec3(1e-8, 2e-8, 3e-8);
  b.break_sigma = 3e9;
  b.break_tau = 4.3e9;
  f.bridges.push_back(b);
  TimeSeries ts;
  ts.unit = "Pa";
  ts.push(0, 0.0, 1.0e5);
  ts.push(10, 5e-12, 2.0e5);
  f.observables["pressure_upper"] = ts;
  ProvenanceEntry e;
  e.tool = "test";
  e.version = "0";
  e.command_line = "test --a 1";
  e.start_time = "2026-01-01T00:00:00Z";
  e.end_time = "2026-01-01T00:00:01Z";
  e.seed = 17;
  e.threads = 2;
  e.inputs = {"in.h5"};
  e.settings = {{"alpha", "1.5"}, {"mode", "x"}};
  f.provenance.push_back(e);
  f.extras["contact_slip"] = {{1, 3}, {1e-10, 2e-10, 3e-10}, "m"};
  return f;
}

std::string temp_path(const char* name) {
  return std::string("/tmp/filmdem_test_") + std::to_string(getpid()) + "_" + name;
}
}  // namespace

TEST(film_round_trip_keeps_every_dataset) {
  const Film a = sample_film();
  const std::string path = temp_path("round.h5");
  write_film(path, a);
  const Film b = read_film(path);
  std::remove(path.c_str());
  CHECK(b.size() == a.size());
  CHECK(b.box.edges == a.box.edges);
  CHECK(b.box.periodic == a.box.periodic);
  CHECK(b.step == a.step);
  CHECK(b.time == a.time);
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(b.position[i] == a.position[i]);
    CHECK(b.radius[i] == a.radius[i]);
    CHECK(b.aggregate[i] == a.aggregate[i]);
    CHECK(b.id[i] == a.id[i]);
    CHECK(b.velocity[i] == a.velocity[i]);
    CHECK(b.angular_velocity[i] == a.angular_velocity[i]);
    CHECK(b.orientation[i] == a.orientation[i]);
  }
  CHECK(b.bridges.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto &x = a.bridges[k], &y = b.bridges[k];
    CHECK(x.i == y.i && x.j == y.j && x.rest_length == y.rest_length);
    CHECK(x.bridge_radius == y.bridge_radius && x.normal_force == y.normal_force);
    CHECK(x.shear_force == y.shear_force && x.twist_moment == y.twist_moment);
    CHECK(x.bend_moment == y.bend_moment && x.status == y.status);
    CHECK(x.break_time == y.break_time && x.break_position == y.break_position);
    CHECK(x.break_sigma == y.break_sigma && x.break_tau == y.break_tau);
  }
  CHECK(b.observables.count("pressure_upper") == 1);
  const auto& ts = b.observables.at("pressure_upper");
  CHECK(ts.unit == "Pa" && ts.value == a.observables.at("pressure_upper").value);
  CHECK(ts.step == a.observables.at("pressure_upper").step);
  CHECK(b.provenance.size() == 1);
  const auto &p = a.provenance[0], &q = b.provenance[0];
  CHECK(p.tool == q.tool && p.version == q.version && p.command_line == q.command_line);
  CHECK(p.start_time == q.start_time && p.end_time == q.end_time && p.seed == q.seed);
  CHECK(p.threads == q.threads && p.inputs == q.inputs && p.settings == q.settings);
  CHECK(b.extras.at("contact_slip").values == a.extras.at("contact_slip").values);
  CHECK(b.extras.at("contact_slip").dims == a.extras.at("contact_slip").dims);
}

TEST(film_image_round_trip_and_the_film_without_particles) {
  // The bytes film_image gives read back as the file would (a distributed run's rank 0 sends
  // them); a film of no particles keeps its box, frame, observables, provenance and extras (what
  // the other ranks take of an input whose primaries rank 0 hands out).
  const Film a = sample_film();
  const Film b = read_film_image(film_image(a), "<image>");
  CHECK(b.size() == a.size() && b.position == a.position && b.radius == a.radius);
  CHECK(b.bridges.size() == a.bridges.size() && b.bridges[1].j == a.bridges[1].j);
  Film shell = a;
  shell.position.clear();
  shell.radius.clear();
  shell.aggregate.clear();
  shell.id.clear();
  shell.velocity.clear();
  shell.angular_velocity.clear();
  shell.orientation.clear();
  shell.bridges.clear();
  const Film c = read_film_image(film_image(shell), "<image>");
  CHECK(c.size() == 0 && c.bridges.empty());
  CHECK(c.box.edges == a.box.edges && c.box.periodic == a.box.periodic);
  CHECK(c.step == a.step && c.time == a.time);
  CHECK(c.observables.at("pressure_upper").value == a.observables.at("pressure_upper").value);
  CHECK(c.provenance.size() == 1 && c.provenance[0].settings == a.provenance[0].settings);
  CHECK(c.extras.at("contact_slip").values == a.extras.at("contact_slip").values);
}

TEST(film_units_attribute_is_honoured) {
  // A file whose positions and radii are stored in nm must read back in metres.
  const std::string path = temp_path("nm.h5");
  {
    h5::Writer w(path);
    w.group("/particles/all/box");
    w.attr("/particles/all/box", "dimension", std::vector<std::int64_t>{3});
    w.attr("/particles/all/box", "boundary",
           std::vector<std::string>{"periodic", "periodic", "none"});
    const double edges[3] = {100, 100, 50};
    w.write("/particles/all/box/edges", edges, {3}, "nm");
    const double pos[6] = {1, 2, 3, 4, 5, 6};
    w.write("/particles/all/position/value", pos, {1, 2, 3}, "nm");
    const double rad[2] = {4.5, 5.0};
    w.write("/particles/all/radius", rad, {2}, "nm");
    w.commit();
  }
  const Film f = read_film(path);
  std::remove(path.c_str());
  CHECK_REL(f.position[1][2], 6e-9, 1e-12);
  CHECK_REL(f.radius[0], 4.5e-9, 1e-12);
  CHECK_REL(f.box.edges[2], 50e-9, 1e-12);
  CHECK(f.aggregate[1] == 1);  // no aggregate labels: each particle on its own
}

TEST(writer_without_commit_leaves_nothing) {
  const std::string path = temp_path("partial.h5");
  {
    h5::Writer w(path);
    const double x = 1;
    w.write("/x", &x, {1});
  }
  CHECK(access(path.c_str(), F_OK) != 0);
}

TEST(validation_rejects_bad_films) {
  Film f = sample_film();
  f.radius[2] = -1e-9;
  CHECK_THROWS(f.validate("x"), DataError);
  f = sample_film();
  f.position[1][0] = std::nan("");
  CHECK_THROWS(f.validate("x"), DataError);
  f = sample_film();
  f.bridges[0].j = 99;
  CHECK_THROWS(f.validate("x"), DataError);
  f = sample_film();
  f.aggregate.pop_back();
  CHECK_THROWS(f.validate("x"), DataError);
  const std::string path = temp_path("bad.h5");
  f = sample_film();
  f.radius[0] = 0;
  CHECK_THROWS(write_film(path, f), DataError);
  CHECK(access(path.c_str(), F_OK) != 0);
}
