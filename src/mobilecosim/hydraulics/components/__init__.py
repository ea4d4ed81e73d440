"""Components of a hydraulic circuit declared for a netlist (docs/theory/hydraulics_components.md).

Each module holds one component: a parameter schema (:class:`~mobilecosim.params.schema.ParameterSet`, SI, units in
the key names, ranges, sources in the shipped sets), a ``pack`` method that writes the component's slice of the
circuit's packed parameter vector (index constants ``<PREFIX>_*`` and its length ``N_<PREFIX>``), and
``@njit(inline="always")`` flow functions of (packed parameters ``w`` at offset ``o``, port pressures [Pa], own
states, inputs) that return, as one flat tuple, the flows the component sends into the nodes at its ports
[m^3/s], their partial derivatives with respect to the port pressures and own states (the Jacobian entries of
the circuit's Newton iteration), and the time derivatives of its own states with their partial derivatives.

Sign rule: a flow into a port's node is positive (it fills that node); a two-port restriction that passes q from
its inlet to its outlet sends -q into the inlet node and +q into the outlet node, and returns q once. Volumes a
component adds to a node (a cylinder chamber, a hose) are returned as volumes [m^3] with their derivatives, and
the node's pressure rate is :func:`mobilecosim.hydraulics.components.line.node_pressure_rate`.

Every restriction uses the one orifice law of :func:`mobilecosim.hydraulics.fluid.orifice` (inlined); the
orifice constant K = Cd sqrt(2/rho) and the laminar width dp_tr are the circuit's, passed in.

Modules: :mod:`.relief` (pressure-relief valve, main or port relief), :mod:`.cylinder` (double-acting cylinder with
a mass load), :mod:`.section` (directional control valve section with its pressure compensator), :mod:`.motor`
(hydraulic motor with an inertia load), :mod:`.line` (line volume and hose compliance)."""
