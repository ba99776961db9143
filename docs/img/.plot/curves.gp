set terminal pngcairo noenhanced size 1400,1000 font ',10'
set output '/work/main/docs/img/tradeoffs_curves.png'
set datafile separator ','
set multiplot layout 2,1
set grid
set key outside right top
set xlabel 'axial strain [%]'
set ylabel 'tensile stress 2P/(pi D t) [kPa]'
set xrange [0:4.5]
set yrange [0:*]
set title 'resolution (0.01 m/s)'
plot '/work/study/runs/res12/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res12: N=12, 0.01 m/s', '/work/study/runs/res16/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res16: N=16, 0.01 m/s', '/work/study/runs/res24/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res24: N=24, 0.01 m/s', '/work/study/runs/res32/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res32: N=32, 0.01 m/s', '/work/study/runs/res40/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res40: N=40, 0.01 m/s', '/work/study/runs/res48/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res48: N=48, 0.01 m/s', '/work/study/runs/ref/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'ref: N=64, 0.01 m/s'
set title 'N = 24: loading rate, local damping, ADR'
plot '/work/study/runs/rate24_0.001/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'rate24_0.001: N=24, 0.001 m/s', '/work/study/runs/res24/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res24: N=24, 0.01 m/s'
unset multiplot
