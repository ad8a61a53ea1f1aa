# Helpers of the report stage (workflow/rules/report.smk). HTML pages of the reproduction built from whatever the other stages produce.
# The index waits for the registry items (insectmodel.report.registry) that some rule of the workflow
# produces; the others are listed in the report as not regenerated, with the reason. Registering a
# stage's output is a one-line change in the registry.
from insectmodel.report import registry as report_registry
from insectmodel.report.schematics import SCHEMATICS as REPORT_SCHEMATICS

REPORT_RULES = ("report_schematics", "report_animal_traces", "report_animal_page", "report_index")
# Stages whose outputs the pages wait for (config report.wait_for_stages; default: all of them).
REPORT_WAIT_FOR = config.get("report", {}).get("wait_for_stages", "all")
# report.tolerances is keyed by registry item: a misspelt item would silently get the default bound
_REPORT_UNKNOWN_TOLERANCES = sorted(
    set(config.get("report", {}).get("tolerances", {})) - set(report_registry.BY_KEY) - {"default"}
)
if _REPORT_UNKNOWN_TOLERANCES:
    raise ValueError(
        f"config report.tolerances: unknown item(s) {_REPORT_UNKNOWN_TOLERANCES}; the keys are 'default' and "
        "the item keys of src/insectmodel/report/registry.py (e.g. table_4_1, fig_5_6)"
    )


def _report_waits_for(stage):
    return REPORT_WAIT_FOR == "all" or stage in REPORT_WAIT_FOR


def _report_produces(path):
    """Whether a rule of the workflow (other than the report's page rules) writes `path`."""
    return any(r.is_producer(path) for r in workflow.rules if r.name not in REPORT_RULES[1:])


def report_produced_keys(*_):
    keys = report_registry.producible(_report_produces, str(RESULTS))
    return sorted(k for k in keys if _report_waits_for(report_registry.BY_KEY[k].stage))


def report_index_inputs(wildcards):
    paths = []
    for key in report_produced_keys():
        for out in report_registry.BY_KEY[key].outputs:
            path = str(RESULTS / out)
            if _report_produces(path):
                paths.append(path)
    return paths


# The index also lists, under "Other results", the tables and figures of the workflow that no registry item
# claims (the working-point map, the recovery tables, ...), read from results/ when it is built: it waits for
# them too, or it would list whichever of them happened to be finished (one stage's rule file = its stage).
def report_other_inputs(wildcards):
    paths = []
    for r in workflow.rules:
        stage = Path(r.snakefile).stem
        if r.name in REPORT_RULES[1:] or stage == "population_study" or not _report_waits_for(stage):
            continue
        for out in r.output:
            path = str(out)
            if not r.wildcard_names and Path(path).parent in (RESULTS / "figures", RESULTS / "tables"):
                paths.append(path)
    return sorted(set(paths))


def report_animal_inputs(wildcards):
    a = wildcards.animal
    paths = [str(RESULTS / "validation" / f"{a}.status.json"), str(RESULTS / "validation" / f"{a}.tsv")]
    if animal_passed_validation(a):
        for section in report_registry.ANIMAL_SECTIONS:
            if not _report_waits_for(section.stage):
                continue
            eligible = globals().get(section.eligible) if section.eligible else None
            if eligible is not None and a not in eligible():
                continue
            paths += [str(RESULTS / o) for o in section.outputs_for(a) if _report_produces(str(RESULTS / o))]
    return paths


# The opt-in population study (issue 17): its pooled outputs join the index when `population_study` is a target
# of this run (inputs: the index waits for them) or exist from an earlier run (a param only: a default run never
# pulls the study into its DAG; the param re-makes the index once they appear).
def _population_study_requested():
    targets = getattr(getattr(workflow, "dag_settings", None), "targets", None) or ()
    return "population_study" in targets


def report_population_study_inputs(wildcards):
    if not _population_study_requested():
        return []
    return [str(RESULTS / o) for o in report_registry.POPULATION_STUDY_OUTPUTS]


def report_population_study_present(wildcards):
    return [
        o for o in report_registry.POPULATION_STUDY_OUTPUTS if _population_study_requested() or (RESULTS / o).is_file()
    ]
