"""OpenRocket designs (.ork): safe reading, import to a rocket file, comparison, export.

* :mod:`~gncsim.openrocket.reader`: plain-XML, ZIP or gzip .ork files, without entity expansion and with size caps;
* :mod:`~gncsim.openrocket.components`: the component tree and its placement to stations;
* :mod:`~gncsim.openrocket.mass`: mass, CG and inertia the way OpenRocket computes them;
* :mod:`~gncsim.openrocket.stored_simulation`: OpenRocket's stored simulations;
* :mod:`~gncsim.openrocket.mapping`: the design as a gncsim rocket file;
* :mod:`~gncsim.openrocket.yaml_writer`: the commented YAML;
* :mod:`~gncsim.openrocket.comparison`: the imported rocket flown beside the stored simulation;
* :mod:`~gncsim.openrocket.export`: a rocket file as an .ork.
"""

__all__ = ["reader", "components", "mass", "stored_simulation", "mapping", "yaml_writer", "comparison", "export"]
