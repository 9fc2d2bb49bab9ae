# Every compartment of the scenario, stamped with simulated time.
Header header
CompartmentState[] compartments
