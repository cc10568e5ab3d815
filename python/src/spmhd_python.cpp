// spmhd._spmhd: pybind11 binding of the coupling API (include/spmhd/spmhd.hpp) for petsc4py programs.
// PETSc objects cross as petsc4py objects sharing the same handles (PyPetsc*_New adds a reference,
// PyPetsc*_Get borrows one); the state Vec is the zero-copy view of the swarm field "state". A
// PETSc error becomes petsc4py's PETSc.Error with the message of the failing check. The Python
// layer (spmhd/module.py) documents each call.
#include <petsc4py/petsc4py.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "spmhd/spmhd.hpp"

namespace py = pybind11;

namespace {

void Check(PetscErrorCode ierr) {
  if (!ierr) return;
  if (!PyErr_Occurred()) PyPetscError_Set(ierr);
  throw py::error_already_set();
}

// Base object of a numpy view onto memory the module owns (a no-op capsule: no copy, no free).
py::capsule View() {
  static int tag;
  return py::capsule(&tag, [](void *) {});
}

using Reals = py::array_t<PetscReal, py::array::c_style | py::array::forcecast>;
using Ids = py::array_t<PetscInt64, py::array::c_style | py::array::forcecast>;

py::dict LayoutDict(const SpmhdStateLayout &l) {
  py::dict d;
  d["nvar"] = l.nvar;
  d["x"] = l.ix;
  d["v"] = l.iv;
  d["u"] = l.iu;
  d["alpha"] = l.ialpha;
  d["B"] = l.iB;
  d["psi"] = l.ipsi;
  d["A"] = l.iA;
  d["phi"] = l.iphi;
  d["alpha_euler"] = l.iealpha;
  d["beta_euler"] = l.iebeta;
  return d;
}

// One module and what Python lent it: the callbacks and the outstanding state Vec.
class Module {
 public:
  explicit Module(py::object comm) { Check(SpmhdCreate(PyPetscComm_Get(comm.ptr()), &s_)); }
  ~Module() {
    PetscBool finalized = PETSC_TRUE;
    (void)PetscFinalized(&finalized);
    if (!s_ || finalized) return;  // at interpreter exit petsc4py may have finalized PETSc already
    if (U_) (void)SpmhdDestroyStateVec(s_, &U_);
    (void)SpmhdDestroy(&s_);
  }
  Spmhd Get() const {
    if (!s_) throw std::runtime_error("spmhd module already destroyed");
    return s_;
  }
  void Destroy() {
    if (U_) Check(SpmhdDestroyStateVec(Get(), &U_));
    Check(SpmhdDestroy(&s_));
  }
  // The arrays are copied by SpmhdSetParticles; shapes are checked here.
  void SetParticles(PetscInt dim, Reals lo, Reals hi, Reals x, Reals v, Reals m, Reals u, Reals h, py::object id, py::object B,
                    py::object A) {
    const py::ssize_t n = m.size();
    auto need = [&](const Reals &a, py::ssize_t size, const char *name) {
      if (a.size() != size) throw py::value_error(std::string("set_particles: ") + name + " has " + std::to_string(a.size()) +
                                                  " values, expected " + std::to_string(size));
    };
    need(lo, 3, "lo");
    need(hi, 3, "hi");
    need(x, 3 * n, "x");
    need(v, 3 * n, "v");
    need(u, n, "u");
    need(h, n, "h");
    Ids ids;
    Reals Ba, Aa;
    SpmhdParticles p = {};
    p.dim = dim;
    for (int d = 0; d < 3; ++d) {
      p.lo[d] = lo.data()[d];
      p.hi[d] = hi.data()[d];
    }
    p.n = (PetscInt)n;
    p.x = x.data();
    p.v = v.data();
    p.m = m.data();
    p.u = u.data();
    p.h = h.data();
    if (!id.is_none()) {
      ids = id.cast<Ids>();
      if (ids.size() != n) throw py::value_error("set_particles: id has " + std::to_string(ids.size()) + " values, expected " + std::to_string(n));
      p.id = ids.data();
    }
    if (!B.is_none()) {
      Ba = B.cast<Reals>();
      need(Ba, 3 * n, "B");
      p.B = Ba.data();
    }
    if (!A.is_none()) {
      Aa = A.cast<Reals>();
      need(Aa, 3 * n, "A");
      p.A = Aa.data();
    }
    Check(SpmhdSetParticles(Get(), &p));
  }
  void Step(PetscReal dt) {
    if (U_) throw std::runtime_error("spmhd: restore the state Vec (leave the 'with module.state()' block) before stepping");
    Check(SpmhdStep(Get(), dt));
  }
  py::object CreateState() {
    if (U_) throw std::runtime_error("spmhd: the state Vec is already out (one 'with module.state()' at a time)");
    Check(SpmhdCreateStateVec(Get(), &U_));
    return py::reinterpret_steal<py::object>(PyPetscVec_New(U_));
  }
  // Gives the module's reference back (the swarm field is restored); Python then destroys its own.
  void RestoreState() {
    if (U_) Check(SpmhdDestroyStateVec(Get(), &U_));
  }
  // External rates: fn(t, state, mass, rates) with (n, nvar), (n,) and (n, nvar) arrays viewing the
  // module's memory; fn adds to rates in place.
  void SetExternalRates(py::object fn) {
    ext_ = fn;
    Check(SpmhdSetExternalRates(Get(), fn.is_none() ? nullptr : ExtTrampoline, this));
  }
  // Resistivity: fn(x) with x an (n, 3) array returns n values eta >= 0.
  void SetResistivity(py::object fn) {
    eta_ = fn;
    Check(SpmhdSetResistivity(Get(), fn.is_none() ? nullptr : EtaTrampoline, this));
  }

 private:
  static PetscErrorCode ExtTrampoline(void *ctx, PetscReal t, PetscInt n, const SpmhdStateLayout *lay, const PetscReal *state,
                                      const PetscReal *mass, PetscReal *rates) {
    auto *self = (Module *)ctx;
    try {
      const py::ssize_t nn = n, nv = lay->nvar;
      py::array_t<PetscReal> S({nn, nv}, state, View()), M({nn}, mass, View()), R({nn, nv}, rates, View());
      S.attr("setflags")(py::arg("write") = false);
      M.attr("setflags")(py::arg("write") = false);
      self->ext_(t, S, M, R);
    } catch (py::error_already_set &e) {
      e.restore();
      return PETSC_ERR_USER;
    }
    return 0;
  }
  static PetscErrorCode EtaTrampoline(void *ctx, PetscInt n, const PetscReal *x, PetscReal *eta) {
    auto *self = (Module *)ctx;
    try {
      py::array_t<PetscReal> X({(py::ssize_t)n, (py::ssize_t)3}, x, View());
      X.attr("setflags")(py::arg("write") = false);
      Reals e = self->eta_(X).cast<Reals>();
      if (e.size() != n) throw py::value_error("resistivity callback returned " + std::to_string(e.size()) + " values for " + std::to_string(n) + " particles");
      std::copy(e.data(), e.data() + n, eta);
    } catch (py::error_already_set &e) {
      e.restore();
      return PETSC_ERR_USER;
    } catch (std::exception &e) {
      PyErr_SetString(PyExc_ValueError, e.what());
      return PETSC_ERR_USER;
    }
    return 0;
  }

  Spmhd s_ = nullptr;
  Vec U_ = nullptr;
  py::object ext_, eta_;
};

}  // namespace

PYBIND11_MODULE(_spmhd, m) {
  if (import_petsc4py() < 0) throw py::error_already_set();
  m.doc() = "Binding of the spmhd coupling API (include/spmhd/spmhd.hpp); use it through spmhd.Module";
  py::class_<Module>(m, "Module")
      .def(py::init<py::object>(), py::arg("comm"))
      .def("destroy", &Module::Destroy)
      .def("set_options_prefix", [](Module &M, const std::string &p) { Check(SpmhdSetOptionsPrefix(M.Get(), p.c_str())); })
      .def("set_particles", &Module::SetParticles, py::arg("dim"), py::arg("lo"), py::arg("hi"), py::arg("x"), py::arg("v"), py::arg("m"),
           py::arg("u"), py::arg("h"), py::arg("id") = py::none(), py::arg("B") = py::none(), py::arg("A") = py::none())
      .def("set_from_options", [](Module &M) { Check(SpmhdSetFromOptions(M.Get())); })
      .def("set_up", [](Module &M) { Check(SpmhdSetUp(M.Get())); })
      .def("run", [](Module &M) { Check(SpmhdRun(M.Get())); })
      .def("step", &Module::Step, py::arg("dt") = 0.0)
      .def("time_step", [](Module &M) {
        PetscReal dt;
        Check(SpmhdGetTimeStep(M.Get(), &dt));
        return dt;
      })
      .def("step_info", [](Module &M) {
        PetscInt steps;
        PetscInt64 nrhs;
        PetscReal t;
        Check(SpmhdGetStepInfo(M.Get(), &steps, &nrhs, &t));
        return py::make_tuple(steps, nrhs, t);
      })
      .def("layout", [](Module &M) {
        SpmhdStateLayout l;
        Check(SpmhdGetStateLayout(M.Get(), &l));
        return LayoutDict(l);
      })
      .def("swarm", [](Module &M) {
        DM dm;
        Check(SpmhdGetSwarm(M.Get(), &dm));
        if (!dm) throw std::runtime_error("spmhd: no swarm before set_up()");
        return py::reinterpret_steal<py::object>(PyPetscDM_New(dm));
      })
      .def("ts", [](Module &M) {
        TS ts;
        Check(SpmhdGetTS(M.Get(), &ts));
        if (!ts) throw std::runtime_error("spmhd: no TS before set_from_options()");
        return py::reinterpret_steal<py::object>(PyPetscTS_New(ts));
      })
      .def("set_up_ts", [](Module &M, py::object ts) { Check(SpmhdSetUpTS(M.Get(), PyPetscTS_Get(ts.ptr()))); })
      .def("create_state", &Module::CreateState)
      .def("restore_state", &Module::RestoreState)
      .def("compute_rhs", [](Module &M, PetscReal t, py::object U, py::object F) {
        Check(SpmhdComputeRHS(M.Get(), t, PyPetscVec_Get(U.ptr()), PyPetscVec_Get(F.ptr())));
      })
      .def("set_external_rates", &Module::SetExternalRates)
      .def("set_resistivity", &Module::SetResistivity)
      .def("write_snapshot", [](Module &M, const std::string &path) { Check(SpmhdWriteSnapshot(M.Get(), path.c_str())); });
}
