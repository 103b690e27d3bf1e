# Fig. 4c: correlation of contact force and branch vector against I per C
# re-render: cd figures && gnuplot fig4c.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig4c.png'
set title "Fig. 4c:\ncorrelation of contact force and branch vector against I per C (K = 0.001)" noenhanced
set xlabel 'I' noenhanced
set ylabel 'corr' noenhanced
set key outside right noenhanced
set grid
set datafile commentschars '#'
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
plot 'fig4c.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     'fig4c.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     'fig4c.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     'fig4c.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     'fig4c.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     'fig4c.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10'
