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
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
plot 'fig4a.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     'fig4a.law.dat' index 0 using 1:2 with lines lc 1 lw 2 notitle, \
     'fig4a.law.dat' index 1 using 1:2 with lines lc 1 dt 2 notitle, \
     'fig4a.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     'fig4a.law.dat' index 2 using 1:2 with lines lc 2 lw 2 notitle, \
     'fig4a.law.dat' index 3 using 1:2 with lines lc 2 dt 2 notitle, \
     'fig4a.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     'fig4a.law.dat' index 4 using 1:2 with lines lc 3 lw 2 notitle, \
     'fig4a.law.dat' index 5 using 1:2 with lines lc 3 dt 2 notitle, \
     'fig4a.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     'fig4a.law.dat' index 6 using 1:2 with lines lc 4 lw 2 notitle, \
     'fig4a.law.dat' index 7 using 1:2 with lines lc 4 dt 2 notitle, \
     'fig4a.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     'fig4a.law.dat' index 8 using 1:2 with lines lc 5 lw 2 notitle, \
     'fig4a.law.dat' index 9 using 1:2 with lines lc 5 dt 2 notitle, \
     'fig4a.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10', \
     'fig4a.law.dat' index 10 using 1:2 with lines lc 6 lw 2 notitle, \
     'fig4a.law.dat' index 11 using 1:2 with lines lc 6 dt 2 notitle, \
     keyentry with lines lc 'black' lw 2 title 'fit: F0(C)', \
     keyentry with lines lc 'black' dt 2 title 'paper: F0(C)'
