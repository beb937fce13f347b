/*
 * fmi2_master.c: the project's own minimal FMI 2.0 master for the cross-platform tests
 * (`cargo xtask platforms test`, docs/platforms.md). It loads the FMU's shared library with
 * dlopen (Linux) or LoadLibrary (Windows), runs one scenario as Co-Simulation or with a
 * simple fixed-step Model Exchange loop, and writes the outputs at every communication point
 * as CSV with 17 significant digits (enough to give back every bit of a double).
 *
 *   fmi2_master <library> <plan file> <cs|me> <output.csv>
 *
 * The plan file is written by tests/c/plan.py from tests/reference/scenarios.py and the
 * modelDescription.xml: the GUID, the step, the parameter overrides, the value references of
 * the inputs and outputs, and the inputs at every communication point. Reals in the plan are
 * the 16 hex digits of their IEEE-754 bits, so no decimal parsing stands between the plan and
 * the FMU. Exit status: 0 on success, 1 on any FMI status worse than fmi2Warning or a bad
 * plan, 2 on a usage or loading error; the reason goes to stderr.
 *
 * The FMI 2.0 types are declared here from the standard (section 2.1) so that the master
 * needs no headers but the C library's (and tests/c/master_util.h, shared with fmi3_master.c).
 */
#define MASTER_NAME "fmi2_master"
#define MASTER_VR unsigned int /* fmi2ValueReference */
#include "master_util.h"

/* ---- FMI 2.0 types (fmi2TypesPlatform.h, fmi2FunctionTypes.h) ---- */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;
#define fmi2True 1
#define fmi2False 0

typedef fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                                     fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*ComponentOnly)(fmi2Component);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *);
typedef fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Integer *);
typedef fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Boolean *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*NewDiscreteStates)(fmi2Component, fmi2EventInfo *);
typedef fmi2Status (*CompletedIntegratorStep)(fmi2Component, fmi2Boolean, fmi2Boolean *, fmi2Boolean *);
typedef fmi2Status (*SetTime)(fmi2Component, fmi2Real);
typedef fmi2Status (*SetStates)(fmi2Component, const fmi2Real *, size_t);
typedef fmi2Status (*GetVector)(fmi2Component, fmi2Real *, size_t);
typedef void *fmi2FMUstate;
typedef char fmi2Byte;
typedef fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
typedef fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte *, size_t);
typedef fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *);
typedef const char *(*GetString)(void);

/* ---- the FMU ---- */
typedef struct {
    Library lib;
    Instantiate instantiate;
    FreeInstance free_instance;
    SetupExperiment setup_experiment;
    ComponentOnly enter_init, exit_init, terminate, enter_event_mode, enter_continuous_time_mode;
    SetReal set_real;
    GetReal get_real;
    SetInteger set_integer;
    GetInteger get_integer;
    SetBoolean set_boolean;
    DoStep do_step;
    NewDiscreteStates new_discrete_states;
    CompletedIntegratorStep completed_integrator_step;
    SetTime set_time;
    SetStates set_states;
    GetVector get_states, get_derivatives, get_event_indicators;
    GetString get_version, get_types_platform;
    GetFMUstate get_state;
    SetFMUstate set_state;
    FreeFMUstate free_state;
    SerializedFMUstateSize state_size;
    SerializeFMUstate serialize_state;
    DeSerializeFMUstate deserialize_state;
} Fmu;

static void *need(Library lib, const char *name) {
    void *f = symbol(lib, name);
    if (!f) die(2, "the library does not export %s", name);
    return f;
}

#define LOAD(field, type, name) fmu->field = (type)(uintptr_t)need(fmu->lib, name)
static void load_fmu(const char *path, Fmu *fmu) {
    fmu->lib = load_library(path);
    if (!fmu->lib) die(2, "cannot load %s: %s", path, load_error());
    LOAD(instantiate, Instantiate, "fmi2Instantiate");
    LOAD(free_instance, FreeInstance, "fmi2FreeInstance");
    LOAD(setup_experiment, SetupExperiment, "fmi2SetupExperiment");
    LOAD(enter_init, ComponentOnly, "fmi2EnterInitializationMode");
    LOAD(exit_init, ComponentOnly, "fmi2ExitInitializationMode");
    LOAD(terminate, ComponentOnly, "fmi2Terminate");
    LOAD(enter_event_mode, ComponentOnly, "fmi2EnterEventMode");
    LOAD(enter_continuous_time_mode, ComponentOnly, "fmi2EnterContinuousTimeMode");
    LOAD(set_real, SetReal, "fmi2SetReal");
    LOAD(get_real, GetReal, "fmi2GetReal");
    LOAD(set_integer, SetInteger, "fmi2SetInteger");
    LOAD(get_integer, GetInteger, "fmi2GetInteger");
    LOAD(set_boolean, SetBoolean, "fmi2SetBoolean");
    LOAD(do_step, DoStep, "fmi2DoStep");
    LOAD(new_discrete_states, NewDiscreteStates, "fmi2NewDiscreteStates");
    LOAD(completed_integrator_step, CompletedIntegratorStep, "fmi2CompletedIntegratorStep");
    LOAD(set_time, SetTime, "fmi2SetTime");
    LOAD(set_states, SetStates, "fmi2SetContinuousStates");
    LOAD(get_states, GetVector, "fmi2GetContinuousStates");
    LOAD(get_derivatives, GetVector, "fmi2GetDerivatives");
    LOAD(get_event_indicators, GetVector, "fmi2GetEventIndicators");
    LOAD(get_version, GetString, "fmi2GetVersion");
    LOAD(get_types_platform, GetString, "fmi2GetTypesPlatform");
    LOAD(get_state, GetFMUstate, "fmi2GetFMUstate");
    LOAD(set_state, SetFMUstate, "fmi2SetFMUstate");
    LOAD(free_state, FreeFMUstate, "fmi2FreeFMUstate");
    LOAD(state_size, SerializedFMUstateSize, "fmi2SerializedFMUstateSize");
    LOAD(serialize_state, SerializeFMUstate, "fmi2SerializeFMUstate");
    LOAD(deserialize_state, DeSerializeFMUstate, "fmi2DeSerializeFMUstate");
}

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    /* The FMU formats its messages itself (no '%' directives are expanded here). */
    fprintf(stderr, "[%s] %s (status %d): %s\n", instance ? instance : "?", category ? category : "?", (int)status,
            message ? message : "");
}

static const char *current_call = "";
static void check(fmi2Status s, const char *what) {
    if (s > fmi2Warning) die(1, "%s returned status %d (while %s)", what, (int)s, current_call);
}

static void write_row(FILE *out, const Fmu *fmu, fmi2Component c, const Plan *p, double t) {
    fmi2Real r[MAX_OUT];
    fmi2Integer n[MAX_OUT];
    size_t i;
    check(fmu->get_real(c, p->real_vr, p->nreal, r), "fmi2GetReal");
    check(fmu->get_integer(c, p->int_vr, p->nint, n), "fmi2GetInteger");
    fprintf(out, "%.17g", t);
    for (i = 0; i < p->nreal; i++) fprintf(out, ",%.17g", r[i]);
    for (i = 0; i < p->nint; i++) fprintf(out, ",%d", n[i]);
    fputc('\n', out);
}

static void set_params(const Fmu *fmu, fmi2Component c, const Plan *p) {
    size_t i;
    for (i = 0; i < p->nparams; i++) {
        const Param *q = &p->params[i];
        if (q->kind == 'r') {
            check(fmu->set_real(c, &q->vr, 1, &q->real), "fmi2SetReal (parameter)");
        } else if (q->kind == 'i') {
            fmi2Integer v = (fmi2Integer)q->integer;
            check(fmu->set_integer(c, &q->vr, 1, &v), "fmi2SetInteger (parameter)");
        } else if (q->kind == 'b') {
            fmi2Boolean v = q->integer ? fmi2True : fmi2False;
            check(fmu->set_boolean(c, &q->vr, 1, &v), "fmi2SetBoolean (parameter)");
        } else {
            die(1, "plan: parameter kind '%c' is not one of FMI 2.0 (r, i, b)", q->kind);
        }
    }
}

/* The communication points exactly as fmpy computes them: 0.0 + k*h. */
static double t_at(const Plan *p, long k) { return 0.0 + (double)k * p->step; }

/* One communication step of a CS run, from point k: the inputs at k, fmi2DoStep. */
static void cs_step(const Fmu *fmu, fmi2Component c, const Plan *p, long k) {
    double t = t_at(p, k);
    check(fmu->set_real(c, p->in_vr, 3, &p->u[3 * k]), "fmi2SetReal (inputs)");
    check(fmu->do_step(c, t, t_at(p, k + 1) - t, fmi2True), "fmi2DoStep");
}

/* The outputs (reals, then integers as doubles) into `row`. */
static void get_outputs(const Fmu *fmu, fmi2Component c, const Plan *p, double *row) {
    fmi2Integer n[MAX_OUT];
    size_t i;
    check(fmu->get_real(c, p->real_vr, p->nreal, row), "fmi2GetReal");
    check(fmu->get_integer(c, p->int_vr, p->nint, n), "fmi2GetInteger");
    for (i = 0; i < p->nint; i++) row[p->nreal + i] = (double)n[i];
}

/* The FMU state on this platform, at communication point k0 of a CS run: the state is saved and
 * serialized, up to ROLLBACK_STEPS steps are taken, the bytes are deserialized and the state set,
 * and the same steps are taken again: every output must have the bits of the first pass. Then
 * the state is set once more from the same bytes, so the run goes on from k0 as if nothing had
 * happened (the CSV is the plain run's). */
#define ROLLBACK_STEPS 5
static void rollback_check(const Fmu *fmu, fmi2Component c, const Plan *p, long k0) {
    static double first[ROLLBACK_STEPS][2 * MAX_OUT];
    double again[2 * MAX_OUT];
    fmi2FMUstate st = NULL;
    size_t size = 0, width = (p->nreal + p->nint) * sizeof(double);
    fmi2Byte *bytes;
    long k, n = p->steps - k0 < ROLLBACK_STEPS ? p->steps - k0 : ROLLBACK_STEPS;
    int pass;
    current_call = "saving the FMU state";
    check(fmu->get_state(c, &st), "fmi2GetFMUstate");
    check(fmu->state_size(c, st, &size), "fmi2SerializedFMUstateSize");
    bytes = (fmi2Byte *)malloc(size ? size : 1);
    if (!bytes) die(2, "out of memory (%lu bytes of FMU state)", (unsigned long)size);
    check(fmu->serialize_state(c, st, bytes, size), "fmi2SerializeFMUstate");
    check(fmu->free_state(c, &st), "fmi2FreeFMUstate");
    if (st != NULL) die(1, "fmi2FreeFMUstate left the state pointer non-NULL");
    for (pass = 0; pass < 3; pass++) {
        if (pass > 0) {
            current_call = "restoring the FMU state";
            check(fmu->deserialize_state(c, bytes, size, &st), "fmi2DeSerializeFMUstate");
            check(fmu->set_state(c, st), "fmi2SetFMUstate");
            check(fmu->free_state(c, &st), "fmi2FreeFMUstate");
        }
        if (pass == 2) break;
        current_call = "stepping after the FMU state was saved";
        for (k = k0; k < k0 + n; k++) {
            cs_step(fmu, c, p, k);
            get_outputs(fmu, c, p, pass == 0 ? first[k - k0] : again);
            if (pass == 1 && memcmp(again, first[k - k0], width) != 0)
                die(1, "after fmi2SetFMUstate the outputs at t = %.17g differ from the first pass", t_at(p, k + 1));
        }
    }
    free(bytes);
}

static void run_cs(const Fmu *fmu, fmi2Component c, const Plan *p, FILE *out) {
    long k;
    double t_stop = t_at(p, p->steps);
    current_call = "initializing";
    check(fmu->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2True, t_stop), "fmi2SetupExperiment");
    set_params(fmu, c, p);
    check(fmu->enter_init(c), "fmi2EnterInitializationMode");
    check(fmu->set_real(c, p->in_vr, 3, &p->u[0]), "fmi2SetReal (inputs)");
    check(fmu->exit_init(c), "fmi2ExitInitializationMode");
    write_row(out, fmu, c, p, 0.0);
    for (k = 0; k < p->steps; k++) {
        if (k == p->steps / 2) rollback_check(fmu, c, p, k);
        current_call = "stepping";
        cs_step(fmu, c, p, k);
        write_row(out, fmu, c, p, t_at(p, k + 1));
    }
    check(fmu->terminate(c), "fmi2Terminate");
}

/* Event iteration: fmi2NewDiscreteStates until no new discrete states are needed. */
static void event_iteration(const Fmu *fmu, fmi2Component c, fmi2EventInfo *info) {
    int n = 0;
    info->newDiscreteStatesNeeded = fmi2True;
    info->terminateSimulation = fmi2False;
    while (info->newDiscreteStatesNeeded && !info->terminateSimulation) {
        check(fmu->new_discrete_states(c, info), "fmi2NewDiscreteStates");
        if (++n > 100) die(1, "no convergence of the event iteration");
    }
    if (info->terminateSimulation) die(1, "the FMU asked to terminate the simulation");
}

/*
 * Model Exchange: explicit Euler with `me_substeps` fixed substeps per communication step.
 * A sign change of an event indicator over a substep is handled as a state event at the end
 * of that substep (no location: this loop tests the interface, not accuracy); an input change
 * at a communication point is a time event (event mode, new inputs, event iteration).
 */
static void run_me(const Fmu *fmu, fmi2Component c, const Plan *p, FILE *out) {
    fmi2EventInfo info;
    double x[16], dx[16], z[16], z_new[16];
    size_t i;
    long k, s;
    double t_stop = t_at(p, p->steps);
    current_call = "initializing";
    check(fmu->setup_experiment(c, fmi2False, 0.0, 0.0, fmi2True, t_stop), "fmi2SetupExperiment");
    set_params(fmu, c, p);
    check(fmu->enter_init(c), "fmi2EnterInitializationMode");
    check(fmu->set_real(c, p->in_vr, 3, &p->u[0]), "fmi2SetReal (inputs)");
    check(fmu->exit_init(c), "fmi2ExitInitializationMode");
    event_iteration(fmu, c, &info);
    check(fmu->enter_continuous_time_mode(c), "fmi2EnterContinuousTimeMode");
    check(fmu->get_states(c, x, p->nx), "fmi2GetContinuousStates");
    check(fmu->get_event_indicators(c, z, p->nz), "fmi2GetEventIndicators");
    write_row(out, fmu, c, p, 0.0);
    current_call = "integrating";
    for (k = 0; k < p->steps; k++) {
        double t0 = t_at(p, k), t1 = t_at(p, k + 1), dt = (t1 - t0) / (double)p->me_substeps;
        if (k > 0 && memcmp(&p->u[3 * k], &p->u[3 * (k - 1)], 3 * sizeof(double)) != 0) {
            /* an input jump at t0: a time event of the master */
            check(fmu->enter_event_mode(c), "fmi2EnterEventMode");
            check(fmu->set_real(c, p->in_vr, 3, &p->u[3 * k]), "fmi2SetReal (inputs)");
            event_iteration(fmu, c, &info);
            check(fmu->enter_continuous_time_mode(c), "fmi2EnterContinuousTimeMode");
            check(fmu->get_states(c, x, p->nx), "fmi2GetContinuousStates");
            check(fmu->get_event_indicators(c, z, p->nz), "fmi2GetEventIndicators");
        }
        for (s = 0; s < p->me_substeps; s++) {
            double t = s + 1 == p->me_substeps ? t1 : t0 + (double)(s + 1) * dt;
            fmi2Boolean enter = fmi2False, terminate = fmi2False;
            int event = 0;
            check(fmu->get_derivatives(c, dx, p->nx), "fmi2GetDerivatives");
            for (i = 0; i < p->nx; i++) x[i] += dt * dx[i];
            check(fmu->set_time(c, t), "fmi2SetTime");
            check(fmu->set_states(c, x, p->nx), "fmi2SetContinuousStates");
            check(fmu->get_event_indicators(c, z_new, p->nz), "fmi2GetEventIndicators");
            for (i = 0; i < p->nz; i++) event |= sign_changed(z[i], z_new[i]);
            check(fmu->completed_integrator_step(c, fmi2True, &enter, &terminate), "fmi2CompletedIntegratorStep");
            if (terminate) die(1, "the FMU asked to terminate the simulation");
            if (event || enter || (info.nextEventTimeDefined && t >= info.nextEventTime)) {
                check(fmu->enter_event_mode(c), "fmi2EnterEventMode");
                event_iteration(fmu, c, &info);
                check(fmu->enter_continuous_time_mode(c), "fmi2EnterContinuousTimeMode");
                check(fmu->get_states(c, x, p->nx), "fmi2GetContinuousStates");
                check(fmu->get_event_indicators(c, z_new, p->nz), "fmi2GetEventIndicators");
            }
            memcpy(z, z_new, sizeof z);
        }
        write_row(out, fmu, c, p, t1);
    }
    check(fmu->terminate(c), "fmi2Terminate");
}

int main(int argc, char **argv) {
    Plan plan;
    Fmu fmu;
    FILE *out;
    fmi2Component c;
    fmi2CallbackFunctions cb;
    int me;
    if (argc != 5 || (strcmp(argv[3], "cs") != 0 && strcmp(argv[3], "me") != 0))
        die(2, "usage: fmi2_master <library> <plan> <cs|me> <output.csv>");
    me = strcmp(argv[3], "me") == 0;
    read_plan(argv[2], &plan, "fmi2_master_plan", "guid");
    load_fmu(argv[1], &fmu);
    if (strcmp(fmu.get_version(), "2.0") != 0) die(1, "fmi2GetVersion is '%s', not 2.0", fmu.get_version());
    if (strcmp(fmu.get_types_platform(), "default") != 0) die(1, "fmi2GetTypesPlatform is not 'default'");
    cb.logger = logger;
    cb.allocateMemory = calloc;
    cb.freeMemory = free;
    cb.stepFinished = NULL;
    cb.componentEnvironment = NULL;
    c = fmu.instantiate("master", me ? fmi2ModelExchange : fmi2CoSimulation, plan.id, "file:///", &cb, fmi2False,
                        fmi2False);
    if (!c) die(1, "fmi2Instantiate returned NULL");
    out = fopen(argv[4], "wb"); /* "b": the same bytes on Windows (no CRLF) */
    if (!out) die(2, "cannot write %s", argv[4]);
    fprintf(out, "%s\n", plan.names);
    if (me) {
        run_me(&fmu, c, &plan, out);
    } else {
        run_cs(&fmu, c, &plan, out);
    }
    if (fclose(out) != 0) die(2, "cannot write %s", argv[4]);
    fmu.free_instance(c);
    close_library(fmu.lib);
    free(plan.u);
    return 0;
}
