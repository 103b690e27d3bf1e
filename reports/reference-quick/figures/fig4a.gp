# Fig. 4a: force fluctuation F against I per C, F0(C) = 1 + alphac C
# re-render: cd figures && gnuplot fig4a.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig4a.png'
set title "Fig. 4a:\nforce fluctuation F against I per C, F0(C) = 1 + alphac C (K = 0.001)" noenhanced
set xlabel 'I' noenhanced
set ylabel 'F' noenhanced
set logscale x
set key outside right noenhanced
set grid
set datafile commentschars '#'
K = 0.001
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
alphac = 0.25643
model(x, c, i) = 1 + alphac*c
plot 'fig4a.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     model(x, 0, 0) with lines lc 1 notitle, \
     'fig4a.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     model(x, 0.5, 0) with lines lc 2 notitle, \
     'fig4a.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     model(x, 1, 0) with lines lc 3 notitle, \
     'fig4a.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     model(x, 2, 0) with lines lc 4 notitle, \
     'fig4a.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     model(x, 5, 0) with lines lc 5 notitle, \
     'fig4a.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10', \
     model(x, 10, 0) with lines lc 6 notitle
