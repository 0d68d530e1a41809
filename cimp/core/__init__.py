"""cimp's core: the interfaces every plugin implements (one abstract base per concept:
robot, dynamics, terrain, contact, relaxation, transcription, solver, task, warm start,
recipe), the data types that flow between them (NLP, Plan, SolveResult) and the engine
that composes them (config, registry, phase, pipeline). It imports no implementation
package; built-ins live in the package named for their concept."""
