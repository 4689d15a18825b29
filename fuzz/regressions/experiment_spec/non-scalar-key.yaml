scenarios: [paper-1, paper-2]
planners:
  - combined
 
  - combined
  - {na…e: short, {m3s-step: 9.03, set: [map.roi_t_reshold>0.5]}}
trials: 3
seed: 5
budget: 30
arm: uÚÚÚÚÚÚÚÚÚÚÚÚÚÚÚÚÚÚnnnnnnttresults
