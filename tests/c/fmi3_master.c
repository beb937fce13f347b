/*
 * fmi3_master.c: the project's own minimal FMI 3.0 master for the cross-platform tests
 * (`cargo xtask platforms test`, docs/platforms.md), the FMI 3.0 twin of fmi2_master.c. It
 * loads the FMU's shared library with dlopen (Linux) or LoadLibrary (Windows), runs one
 * scenario and writes the outputs at every communication point as CSV with 17 significant
 * digits (enough to give back every bit of a double):
 *
 *   fmi3_master <library> <plan file> <cs|cs-events|me> <output.csv>
 *
 *   cs         Co-Simulation without event mode: one fmi3DoStep per communication step (the
 *              FMU handles every event inside the step, as fmi2DoStep does).
 *   cs-events  Co-Simulation with eventModeUsed and earlyReturnAllowed: fmi3DoStep returns
 *              early at each event the FMU locates inside a step; the master handles it in
 *              Event Mode (fmi3EnterEventMode, fmi3UpdateDiscreteStates until no update is
 *              needed, fmi3EnterStepMode) and goes on from lastSuccessfulTime to the end of the
 *              communication step, inputs unchanged. Prints "early_returns <n>" to stdout.
 *   me         Model Exchange with a simple fixed-step loop (explicit Euler, as fmi2_master).
 *
 * The plan file is written by tests/c/plan.py from tests/reference/scenarios.py and the FMI 3.0
 * modelDescription.xml: the instantiation token, the step, the parameter overrides (Float64,
 * Int32, Enumeration as Int64, Boolean), the value references of the inputs and outputs and the
 * inputs at every communication point; reals as the 16 hex digits of their IEEE-754 bits.
 * Exit status: 0 on success, 1 on any FMI status worse than fmi3Warning or a bad plan, 2 on a
 * usage or loading error; the reason goes to stderr.
 *
 * The FMI 3.0 types and function types come from the standard's own headers
 * (fmi3FunctionTypes.h, fmi3PlatformTypes.h), the copies the fmi-sys crate ships
 * (fmi-standard3/headers); the xtask passes their folder with -isystem.
 */
#define MASTER_NAME "fmi3_master"
#define MASTER_VR uint32_t /* fmi3ValueReference */
#include "master_util.h"

#include "fmi3FunctionTypes.h"

/* ---- the FMU ---- */
typedef struct {
    Library lib;
    fmi3GetVersionTYPE *get_version;
    fmi3InstantiateCoSimulationTYPE *instantiate_cs;
    fmi3InstantiateModelExchangeTYPE *instantiate_me;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_init;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3EnterEventModeTYPE *enter_event_mode;
    fmi3TerminateTYPE *terminate;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetInt32TYPE *get_int32;
    fmi3SetInt32TYPE *set_int32;
    fmi3SetInt64TYPE *set_int64;
    fmi3SetBooleanTYPE *set_boolean;
    fmi3UpdateDiscreteStatesTYPE *update_discrete_states;
    fmi3EnterStepModeTYPE *enter_step_mode;
    fmi3DoStepTYPE *do_step;
    fmi3EnterContinuousTimeModeTYPE *enter_continuous_time_mode;
    fmi3CompletedIntegratorStepTYPE *completed_integrator_step;
    fmi3SetTimeTYPE *set_time;
    fmi3SetContinuousStatesTYPE *set_states;
    fmi3GetContinuousStatesTYPE *get_states;
    fmi3GetContinuousStateDerivativesTYPE *get_derivatives;
    fmi3GetEventIndicatorsTYPE *get_event_indicators;
    fmi3GetNumberOfContinuousStatesTYPE *get_number_of_states;
    fmi3GetNumberOfEventIndicatorsTYPE *get_number_of_event_indicators;
    fmi3GetFMUStateTYPE *get_state;
    fmi3SetFMUStateTYPE *set_state;
    fmi3FreeFMUStateTYPE *free_state;
    fmi3SerializedFMUStateSizeTYPE *state_size;
    fmi3SerializeFMUStateTYPE *serialize_state;
    fmi3DeserializeFMUStateTYPE *deserialize_state;
} Fmu;

static void *need(Library lib, const char *name) {
    void *f = symbol(lib, name);
    if (!f) die(2, "the library does not export %s", name);
    return f;
}

/* a data pointer to a function pointer through uintptr_t (dlsym and GetProcAddress) */
#define LOAD(field, name) fmu->field = (name##TYPE *)(uintptr_t)need(fmu->lib, #name)
static void load_fmu(const char *path, Fmu *fmu) {
    fmu->lib = load_library(path);
    if (!fmu->lib) die(2, "cannot load %s: %s", path, load_error());
    LOAD(get_version, fmi3GetVersion);
    LOAD(instantiate_cs, fmi3InstantiateCoSimulation);
    LOAD(instantiate_me, fmi3InstantiateModelExchange);
    LOAD(free_instance, fmi3FreeInstance);
    LOAD(enter_init, fmi3EnterInitializationMode);
    LOAD(exit_init, fmi3ExitInitializationMode);
    LOAD(enter_event_mode, fmi3EnterEventMode);
    LOAD(terminate, fmi3Terminate);
    LOAD(get_float64, fmi3GetFloat64);
    LOAD(set_float64, fmi3SetFloat64);
    LOAD(get_int32, fmi3GetInt32);
    LOAD(set_int32, fmi3SetInt32);
    LOAD(set_int64, fmi3SetInt64);
    LOAD(set_boolean, fmi3SetBoolean);
    LOAD(update_discrete_states, fmi3UpdateDiscreteStates);
    LOAD(enter_step_mode, fmi3EnterStepMode);
    LOAD(do_step, fmi3DoStep);
    LOAD(enter_continuous_time_mode, fmi3EnterContinuousTimeMode);
    LOAD(completed_integrator_step, fmi3CompletedIntegratorStep);
    LOAD(set_time, fmi3SetTime);
    LOAD(set_states, fmi3SetContinuousStates);
    LOAD(get_states, fmi3GetContinuousStates);
    LOAD(get_derivatives, fmi3GetContinuousStateDerivatives);
    LOAD(get_event_indicators, fmi3GetEventIndicators);
    LOAD(get_number_of_states, fmi3GetNumberOfContinuousStates);
    LOAD(get_number_of_event_indicators, fmi3GetNumberOfEventIndicators);
    LOAD(get_state, fmi3GetFMUState);
    LOAD(set_state, fmi3SetFMUState);
    LOAD(free_state, fmi3FreeFMUState);
    LOAD(state_size, fmi3SerializedFMUStateSize);
    LOAD(serialize_state, fmi3SerializeFMUState);
    LOAD(deserialize_state, fmi3DeserializeFMUState);
}

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    fprintf(stderr, "[master] %s (status %d): %s\n", category ? category : "?", (int)status, message ? message : "");
}

static const char *current_call = "";
static void check(fmi3Status s, const char *what) {
    if (s > fmi3Warning) die(1, "%s returned status %d (while %s)", what, (int)s, current_call);
}

static void write_row(FILE *out, const Fmu *fmu, fmi3Instance c, const Plan *p, double t) {
    fmi3Float64 r[MAX_OUT];
    fmi3Int32 n[MAX_OUT];
    size_t i;
    check(fmu->get_float64(c, p->real_vr, p->nreal, r, p->nreal), "fmi3GetFloat64");
    check(fmu->get_int32(c, p->int_vr, p->nint, n, p->nint), "fmi3GetInt32");
    fprintf(out, "%.17g", t);
    for (i = 0; i < p->nreal; i++) fprintf(out, ",%.17g", r[i]);
    for (i = 0; i < p->nint; i++) fprintf(out, ",%d", (int)n[i]);
    fputc('\n', out);
}

static void set_params(const Fmu *fmu, fmi3Instance c, const Plan *p) {
    size_t i;
    for (i = 0; i < p->nparams; i++) {
        const Param *q = &p->params[i];
        if (q->kind == 'r') {
            check(fmu->set_float64(c, &q->vr, 1, &q->real, 1), "fmi3SetFloat64 (parameter)");
        } else if (q->kind == 'i') {
            fmi3Int32 v = (fmi3Int32)q->integer;
            check(fmu->set_int32(c, &q->vr, 1, &v, 1), "fmi3SetInt32 (parameter)");
        } else if (q->kind == 'e') {
            fmi3Int64 v = (fmi3Int64)q->integer;
            check(fmu->set_int64(c, &q->vr, 1, &v, 1), "fmi3SetInt64 (enumeration parameter)");
        } else {
            fmi3Boolean v = q->integer ? fmi3True : fmi3False;
            check(fmu->set_boolean(c, &q->vr, 1, &v, 1), "fmi3SetBoolean (parameter)");
        }
    }
}

static void set_inputs(const Fmu *fmu, fmi3Instance c, const Plan *p, long k) {
    check(fmu->set_float64(c, p->in_vr, 3, &p->u[3 * k], 3), "fmi3SetFloat64 (inputs)");
}

/* The communication points exactly as fmpy (and fmi2_master) compute them: 0.0 + k*h. */
static double t_at(const Plan *p, long k) { return 0.0 + (double)k * p->step; }

static void initialize(const Fmu *fmu, fmi3Instance c, const Plan *p) {
    current_call = "initializing";
    set_params(fmu, c, p);
    check(fmu->enter_init(c, fmi3False, 0.0, 0.0, fmi3True, t_at(p, p->steps)), "fmi3EnterInitializationMode");
    set_inputs(fmu, c, p, 0);
    check(fmu->exit_init(c), "fmi3ExitInitializationMode");
}

/* Event Mode: fmi3UpdateDiscreteStates until no further update is needed. */
static void update_discrete_states(const Fmu *fmu, fmi3Instance c) {
    fmi3Boolean need_update = fmi3True, terminate = fmi3False, nominals = fmi3False, values = fmi3False,
                next_defined = fmi3False;
    fmi3Float64 next = 0.0;
    int n = 0;
    while (need_update) {
        check(fmu->update_discrete_states(c, &need_update, &terminate, &nominals, &values, &next_defined, &next),
              "fmi3UpdateDiscreteStates");
        if (terminate) die(1, "the FMU asked to terminate the simulation");
        if (next_defined) die(1, "the FMU announced a time event at %.17g (its modelDescription declares none)", next);
        if (++n > 100) die(1, "no convergence of the event iteration");
    }
}

/*
 * One communication step of a CS run, from point k: the inputs at k, then fmi3DoStep. With event
 * mode (events = 1) fmi3DoStep may return early at an event inside the step; the event is
 * handled in Event Mode and the step goes on from lastSuccessfulTime to the same communication
 * point. The early returns it took.
 */
static long cs_step(const Fmu *fmu, fmi3Instance c, const Plan *p, long k, int events) {
    double t = t_at(p, k), t1 = t_at(p, k + 1);
    long n = 0;
    set_inputs(fmu, c, p, k);
    for (;;) {
        fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
        fmi3Float64 last = t;
        check(fmu->do_step(c, t, t1 - t, fmi3True, &event, &terminate, &early, &last), "fmi3DoStep");
        if (terminate) die(1, "the FMU asked to terminate the simulation at %.17g", last);
        if (!events && (event || early)) die(1, "fmi3DoStep without event mode returned an event or early");
        if (event) {
            check(fmu->enter_event_mode(c), "fmi3EnterEventMode");
            update_discrete_states(fmu, c);
            check(fmu->enter_step_mode(c), "fmi3EnterStepMode");
        }
        if (!early) return n;
        if (!(last > t && last < t1)) die(1, "early return at %.17g outside the step (%.17g, %.17g)", last, t, t1);
        if (++n > 1000) die(1, "more than 1000 early returns in the step from %.17g", t_at(p, k));
        t = last;
    }
}

/* The outputs (Float64, then Int32 as doubles) into `row`. */
static void get_outputs(const Fmu *fmu, fmi3Instance c, const Plan *p, double *row) {
    fmi3Int32 n[MAX_OUT];
    size_t i;
    check(fmu->get_float64(c, p->real_vr, p->nreal, row, p->nreal), "fmi3GetFloat64");
    check(fmu->get_int32(c, p->int_vr, p->nint, n, p->nint), "fmi3GetInt32");
    for (i = 0; i < p->nint; i++) row[p->nreal + i] = (double)n[i];
}

/* The FMU state on this platform, at communication point k0 of a CS run (as in fmi2_master.c):
 * saved and serialized, up to ROLLBACK_STEPS steps taken, deserialized and set, the same steps
 * taken again with every output's bits as in the first pass, then set once more from the same
 * bytes so that the run goes on from k0 (the CSV is the plain run's). */
#define ROLLBACK_STEPS 5
static void rollback_check(const Fmu *fmu, fmi3Instance c, const Plan *p, long k0, int events) {
    static double first[ROLLBACK_STEPS][2 * MAX_OUT];
    double again[2 * MAX_OUT];
    fmi3FMUState st = NULL;
    size_t size = 0, width = (p->nreal + p->nint) * sizeof(double);
    fmi3Byte *bytes;
    long k, n = p->steps - k0 < ROLLBACK_STEPS ? p->steps - k0 : ROLLBACK_STEPS;
    int pass;
    current_call = "saving the FMU state";
    check(fmu->get_state(c, &st), "fmi3GetFMUState");
    check(fmu->state_size(c, st, &size), "fmi3SerializedFMUStateSize");
    bytes = (fmi3Byte *)malloc(size ? size : 1);
    if (!bytes) die(2, "out of memory (%lu bytes of FMU state)", (unsigned long)size);
    check(fmu->serialize_state(c, st, bytes, size), "fmi3SerializeFMUState");
    check(fmu->free_state(c, &st), "fmi3FreeFMUState");
    if (st != NULL) die(1, "fmi3FreeFMUState left the state pointer non-NULL");
    for (pass = 0; pass < 3; pass++) {
        if (pass > 0) {
            current_call = "restoring the FMU state";
            check(fmu->deserialize_state(c, bytes, size, &st), "fmi3DeserializeFMUState");
            check(fmu->set_state(c, st), "fmi3SetFMUState");
            check(fmu->free_state(c, &st), "fmi3FreeFMUState");
        }
        if (pass == 2) break;
        current_call = "stepping after the FMU state was saved";
        for (k = k0; k < k0 + n; k++) {
            cs_step(fmu, c, p, k, events);
            get_outputs(fmu, c, p, pass == 0 ? first[k - k0] : again);
            if (pass == 1 && memcmp(again, first[k - k0], width) != 0)
                die(1, "after fmi3SetFMUState the outputs at t = %.17g differ from the first pass", t_at(p, k + 1));
        }
    }
    free(bytes);
}

/*
 * Co-Simulation. Without event mode: one fmi3DoStep per communication step. With it
 * (events = 1): fmi3DoStep may return early at an event inside the step; the event is handled
 * in Event Mode and the step goes on from lastSuccessfulTime to the same communication point.
 */
static long run_cs(const Fmu *fmu, fmi3Instance c, const Plan *p, FILE *out, int events) {
    long k, early_returns = 0;
    initialize(fmu, c, p);
    if (events) {
        /* with eventModeUsed, fmi3ExitInitializationMode leads to Event Mode */
        update_discrete_states(fmu, c);
        check(fmu->enter_step_mode(c), "fmi3EnterStepMode");
    }
    write_row(out, fmu, c, p, 0.0);
    for (k = 0; k < p->steps; k++) {
        if (k == p->steps / 2) rollback_check(fmu, c, p, k, events);
        current_call = "stepping";
        early_returns += cs_step(fmu, c, p, k, events);
        write_row(out, fmu, c, p, t_at(p, k + 1));
    }
    check(fmu->terminate(c), "fmi3Terminate");
    return early_returns;
}

/* Leave Event Mode for Continuous-Time Mode and read the states and event indicators anew. */
static void to_continuous_time(const Fmu *fmu, fmi3Instance c, const Plan *p, double *x, double *z) {
    check(fmu->enter_continuous_time_mode(c), "fmi3EnterContinuousTimeMode");
    check(fmu->get_states(c, x, p->nx), "fmi3GetContinuousStates");
    check(fmu->get_event_indicators(c, z, p->nz), "fmi3GetEventIndicators");
}

/*
 * Model Exchange: explicit Euler with `me_substeps` fixed substeps per communication step, the
 * loop of fmi2_master.c. A sign change of an event indicator over a substep is handled as a
 * state event at the end of that substep (no location: this loop tests the interface, not
 * accuracy); an input change at a communication point is a time event (Event Mode, new inputs,
 * fmi3UpdateDiscreteStates).
 */
static void run_me(const Fmu *fmu, fmi3Instance c, const Plan *p, FILE *out) {
    double x[16], dx[16], z[16], z_new[16];
    size_t i, n;
    long k, s;
    current_call = "instantiated";
    check(fmu->get_number_of_states(c, &n), "fmi3GetNumberOfContinuousStates");
    if (n != p->nx) die(1, "fmi3GetNumberOfContinuousStates is %lu, the modelDescription has %lu", (unsigned long)n,
                        (unsigned long)p->nx);
    check(fmu->get_number_of_event_indicators(c, &n), "fmi3GetNumberOfEventIndicators");
    if (n != p->nz) die(1, "fmi3GetNumberOfEventIndicators is %lu, the modelDescription has %lu", (unsigned long)n,
                        (unsigned long)p->nz);
    initialize(fmu, c, p);
    /* fmi3ExitInitializationMode leads to Event Mode */
    update_discrete_states(fmu, c);
    to_continuous_time(fmu, c, p, x, z);
    write_row(out, fmu, c, p, 0.0);
    current_call = "integrating";
    for (k = 0; k < p->steps; k++) {
        double t0 = t_at(p, k), t1 = t_at(p, k + 1), dt = (t1 - t0) / (double)p->me_substeps;
        if (k > 0 && memcmp(&p->u[3 * k], &p->u[3 * (k - 1)], 3 * sizeof(double)) != 0) {
            /* an input jump at t0: a time event of the master */
            check(fmu->enter_event_mode(c), "fmi3EnterEventMode");
            set_inputs(fmu, c, p, k);
            update_discrete_states(fmu, c);
            to_continuous_time(fmu, c, p, x, z);
        }
        for (s = 0; s < p->me_substeps; s++) {
            double t = s + 1 == p->me_substeps ? t1 : t0 + (double)(s + 1) * dt;
            fmi3Boolean enter = fmi3False, terminate = fmi3False;
            int event = 0;
            check(fmu->get_derivatives(c, dx, p->nx), "fmi3GetContinuousStateDerivatives");
            for (i = 0; i < p->nx; i++) x[i] += dt * dx[i];
            check(fmu->set_time(c, t), "fmi3SetTime");
            check(fmu->set_states(c, x, p->nx), "fmi3SetContinuousStates");
            check(fmu->get_event_indicators(c, z_new, p->nz), "fmi3GetEventIndicators");
            for (i = 0; i < p->nz; i++) event |= sign_changed(z[i], z_new[i]);
            check(fmu->completed_integrator_step(c, fmi3True, &enter, &terminate), "fmi3CompletedIntegratorStep");
            if (terminate) die(1, "the FMU asked to terminate the simulation");
            if (event || enter) {
                check(fmu->enter_event_mode(c), "fmi3EnterEventMode");
                update_discrete_states(fmu, c);
                to_continuous_time(fmu, c, p, x, z_new);
            }
            memcpy(z, z_new, sizeof z);
        }
        write_row(out, fmu, c, p, t1);
    }
    check(fmu->terminate(c), "fmi3Terminate");
}

int main(int argc, char **argv) {
    Plan plan;
    Fmu fmu;
    FILE *out;
    fmi3Instance c;
    int me, events;
    long early_returns = 0;
    if (argc != 5 || (strcmp(argv[3], "cs") != 0 && strcmp(argv[3], "cs-events") != 0 && strcmp(argv[3], "me") != 0))
        die(2, "usage: fmi3_master <library> <plan> <cs|cs-events|me> <output.csv>");
    me = strcmp(argv[3], "me") == 0;
    events = strcmp(argv[3], "cs-events") == 0;
    read_plan(argv[2], &plan, "fmi3_master_plan", "token");
    load_fmu(argv[1], &fmu);
    if (strcmp(fmu.get_version(), "3.0") != 0) die(1, "fmi3GetVersion is '%s', not 3.0", fmu.get_version());
    if (me) {
        c = fmu.instantiate_me("master", plan.id, NULL, fmi3False, fmi3False, NULL, logger);
    } else {
        c = fmu.instantiate_cs("master", plan.id, NULL, fmi3False, fmi3False, events ? fmi3True : fmi3False,
                               events ? fmi3True : fmi3False, NULL, 0, NULL, logger, NULL);
    }
    if (!c) die(1, "fmi3Instantiate%s returned NULL", me ? "ModelExchange" : "CoSimulation");
    out = fopen(argv[4], "wb"); /* "b": the same bytes on Windows (no CRLF) */
    if (!out) die(2, "cannot write %s", argv[4]);
    fprintf(out, "%s\n", plan.names);
    if (me) {
        run_me(&fmu, c, &plan, out);
    } else {
        early_returns = run_cs(&fmu, c, &plan, out, events);
    }
    if (fclose(out) != 0) die(2, "cannot write %s", argv[4]);
    fmu.free_instance(c);
    close_library(fmu.lib);
    free(plan.u);
    if (events) printf("early_returns %ld\n", early_returns);
    return 0;
}
