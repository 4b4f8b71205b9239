add_library(roasweep_models STATIC model.cpp design_space.cpp pm_design.cpp registry.cpp pm_plant.cpp pm_closed_loop.cpp pm_levitation.cpp pm_certificate.cpp pm_certificate_level.cpp pm_certificate_sat.cpp pm_cell_certificate.cpp pm_cell_magnet.cpp pm_certificate_flow.cpp pm_certificate_corner.cpp ce152_certificate.cpp ce152_lqr_certificate.cpp
  em_lead.cpp em_lead_certificate.cpp em_lead_certificate_cover.cpp em_lead_certificate_flow.cpp em1d.cpp em2d.cpp ce152.cpp ce152_spec.cpp ce152_design.cpp ce152_ident.cpp)
target_link_libraries(roasweep_models PUBLIC roasweep_engine)
